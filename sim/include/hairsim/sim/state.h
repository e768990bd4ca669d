// HairState: everything that changes while a hairstyle is simulated. With
// its HairModel it determines every later step; Serialize/Deserialize
// round-trip it bit for bit (snapshots).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hairsim/sim/body.h"
#include "hairsim/sim/environment.h"
#include "hairsim/sim/math.h"
#include "hairsim/sim/status.h"

namespace hairsim {

struct HairModel;

// A spring between two global nodes of different wisps, formed by fixative.
struct Bond {
  int a = 0, b = 0;        // node indices
  double rest_length = 0;  // d_initial, m
  double stiffness = 0;    // k_bond, N / m
};

struct HairState {
  double time = 0.0;     // simulated time, s
  uint64_t steps = 0;    // steps taken
  HeadPose head_pose;    // pose at `time`
  HeadPose head_target;  // pose the head reaches at the end of the next step
  Environment env;

  // Per node (nwisp * nnode).
  std::vector<Vec3> x;               // global skeleton positions, world, m
  std::vector<Vec3> v;               // global skeleton velocities, m/s
  std::vector<double> wetness;       // f in [0, 1]
  std::vector<double> fixative;      // g in [0, 1]
  std::vector<double> fix_strength;  // product strength of the fixative on the node, [0, 1]
  std::vector<Bond> bonds;

  // --- Derived from the fields above (not serialised; recomputed by
  //     UpdateDerived, which every step ends with) ---
  std::vector<Vec3> local;     // local skeleton positions, m
  std::vector<Frame> frame;    // transported frame of segment i (frame[root] = root frame)
  std::vector<double> radius;  // current cross-section radius CR, m
  std::vector<double> mass;    // current mass, kg
};

// Rest state: hair at its rest shape on the head at the identity pose.
HairState MakeRestState(const HairModel& model);

// Recomputes local skeleton, frames, radius and mass from x, wetness, fixative.
void UpdateDerived(const HairModel& model, HairState* state);
// Recomputes radius and mass only, after wetness or fixative changed.
void UpdateSubstanceDerived(const HairModel& model, HairState* state);

// Exact binary form of the non-derived fields (little-endian doubles).
std::string SerializeState(const HairState& state);
// The inverse, checking every field; node and bond counts are checked
// against the bytes that remain before anything is allocated for them.
Status DeserializeState(const HairModel& model, const std::string& bytes, HairState* out);

// Bytes of one node's record in SerializeState (position, velocity,
// wetness, fixative, strength: nine doubles) and of one bond's (two node
// indices, rest length, stiffness).
inline constexpr size_t kStateBytesPerNode = 9 * 8;
inline constexpr size_t kStateBytesPerBond = 2 * 4 + 2 * 8;
// The most bonds a state holds: as many as one pass may hold touching
// section pairs (kMaxSectionPairs), ~96 MB of them.
inline constexpr size_t kMaxBonds = 4'000'000;

// 64-bit FNV-1a hash of SerializeState (for determinism tests).
uint64_t StateHash(const HairState& state);

}  // namespace hairsim
