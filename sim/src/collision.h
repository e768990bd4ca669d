// Collisions of the local skeleton's capsules with the body and with each
// other (docs/MODEL.md 4), and the broad phase they share with bond formation.
// Internal to the core: Step runs these as its collision stages.
#pragma once

#include <cstdint>
#include <vector>

#include "hairsim/sim/math.h"
#include "hairsim/sim/step.h"  // kMaxSectionPairs

namespace hairsim {

struct HairModel;
struct HairState;
struct PosedBody;
class ThreadPool;

// A pair of local-skeleton sections (segments) of different wisps whose
// capsules come within reach. Sections are named by their far node index
// (segment i joins nodes i-1 and i of the same wisp).
struct SectionPair {
  int a = 0, b = 0;     // node index of the far end of each section
  double s = 0, t = 0;  // closest-point parameters along each section
  double distance = 0;  // between the closest points of the two axes, m
};

// Broad phase: a uniform grid of section bounding boxes. Finds every pair of
// sections of different wisps with axis distance < reach * (r_a + r_b), in
// a deterministic order (independent of thread count).
struct SectionGrid {
  struct Entry {
    uint64_t cell;  // key of the cell, ordered x, then y, then z
    int section;    // node index of the section's far end
    // Bit k (x, y, z): the cell is the first the section's box covers along
    // axis k. Bit 3: the section is near its root (no contact with another
    // such section).
    int flags;
  };
  struct Box {
    Eigen::Vector3i lo, hi;    // cell index range
    Eigen::Vector3f min, max;  // inflated bounds, m (a cheap reject before the exact test)
  };
  std::vector<Box> boxes;       // per node: the section ending there
  std::vector<Entry> entries;   // sorted by cell, then section
  std::vector<int> run_start;   // first entry of each cell's run, and the end
  std::vector<Entry> sorted;    // scratch of the counting sort
  std::vector<int> cell_start;  // scratch of the counting sort, per cell
  // Per entry, in entry order and one array per field, so the pair test
  // runs through memory in sequence without branches (it sees ~25
  // candidates for every pair that touches): the section's inflated bounds
  // (m), its wisp, and its flags (see Entry).
  std::vector<float> min_x, min_y, min_z, max_x, max_y, max_z;
  std::vector<int> wisp, flags;
  // Per node, the section ending there in single precision, for the
  // conservative reject before the exact test.
  struct Segment {
    float x, y, z;     // near end, m
    float dx, dy, dz;  // far end minus near end, m
    float r;           // reach times the mean radius plus float rounding's share, m
  };
  std::vector<Segment> segments;                    // per node, like boxes
  std::vector<double> section_radius;               // per node: the section's mean radius, m
  std::vector<std::vector<SectionPair>> per_block;  // scratch, one per block of cells
  std::vector<std::vector<uint8_t>> keep;           // scratch, one per thread
  // Box-overlapping pairs awaiting their tests (single precision, then
  // exact), one array per field so both tests vectorise; ~45 KB.
  struct PairBatch {
    static constexpr int kSize = 256;
    int a[kSize], b[kSize];
    float ux[kSize], uy[kSize], uz[kSize], vx[kSize], vy[kSize], vz[kSize];
    float rx[kSize], ry[kSize], rz[kSize], lim[kSize], gap[kSize];
    int pick[kSize];
    double p0[3][kSize], d1[3][kSize], q0[3][kSize], d2[3][kSize];
    double s[kSize], t[kSize], dist[kSize];
    uint8_t degenerate[kSize];  // a section under a nanometre long
  };
  std::vector<PairBatch> batch;  // one per thread
};

// Fills `pairs` (see SectionGrid). False, with `pairs` empty, when more than
// max_pairs touch: the pass then stops early, and whether it does is the
// same on any thread count.
bool FindSectionPairs(const HairModel& model, const HairState& state, double reach,
                      SectionGrid* grid, ThreadPool* pool, std::vector<SectionPair>* pairs,
                      size_t max_pairs = kMaxSectionPairs);

// Per-node scratch of the hair-hair response, kept between steps (~60
// bytes a node, 0.5 MB for figure 5: fresh pages every step cost more than
// filling them).
struct HairContactScratch {
  std::vector<Vec3> dx;          // summed corrections, m
  std::vector<int> count;        // contacts that move the node
  std::vector<Vec3> tangent;     // unit tangent of the section ending at the node
  std::vector<double> radius;    // mean radius of that section, m
  std::vector<uint8_t> movable;  // 0 for roots (kinematic)
  // On several threads, per pair: its correction and whether it touches.
  std::vector<Vec3> pair_da;
  std::vector<uint8_t> pair_touch;
};

// Hair-hair response (orientation dependent): crossing sections are pushed
// apart, near-parallel sections mostly lose relative velocity. Moves
// state->x (the step turns displacements into velocities). Returns the
// number of contacts. The same bits with or without `pool`.
int ResolveHairContacts(const HairModel& model, const std::vector<SectionPair>& pairs, double dt,
                        ThreadPool* pool, HairContactScratch* scratch, HairState* state);

// Body response for wisp w, root to tip: places the wisp's frames and
// local skeleton from its global nodes and the head pose (`body` is the
// body posed as state->head_pose, made once for all wisps), and moves each
// local capsule that penetrates the body out by moving the global nodes at
// its two ends (weighted by where along it the deepest point lies; the
// first section moves its far node only). contact_normal (nnode entries
// for the wisp) receives the outward normal of each node's contact, or
// zero. Returns the number of contacts.
int ResolveBodyContacts(const HairModel& model, const PosedBody& body, int w, HairState* state,
                        Vec3* contact_normal);

// Hair collisions skip pairs of sections that are both within this many
// segments of their roots: there the scalp holds the hair in place and the
// wisps overlap at rest.
inline constexpr int kRootSectionsWithoutHairContact = 2;

// Deepest penetration of any local capsule into the body (for tests and
// diagnostics), m; <= 0 when all are outside.
double MaxBodyPenetration(const HairModel& model, const HairState& state);

}  // namespace hairsim
