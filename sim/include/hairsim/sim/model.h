// HairModel: everything about a hairstyle that does not change while it is
// simulated (topology, rest shape, masses, materials, body). Built once from
// definitions; const while stepping.
#pragma once

#include <array>
#include <complex>
#include <cstdint>
#include <vector>

#include "hairsim/sim/body.h"
#include "hairsim/sim/groom.h"
#include "hairsim/sim/material.h"
#include "hairsim/sim/math.h"
#include "hairsim/sim/region.h"
#include "hairsim/sim/status.h"

namespace hairsim {

// A generated strand's wander about its offset (BuildStrandGeometry,
// geometry.h's kStrandJitter and kStrandFrizz): three waves as unit
// phasors, each with its phase at the root and its turn from node to
// node, and the frizz's share of kStrandFrizz.
struct StrandWander {
  std::complex<double> x, y, frizz;             // phase at the root
  std::complex<double> step_x, step_y, step_f;  // turn per node
  double frizz_scale = 1.0;                     // [0.3, 1]
  void Next() {                                 // to the next node
    x *= step_x;
    y *= step_y;
    frizz *= step_f;
  }
};

// An interpolated child strand (Blender's "interpolated children"): drawn,
// not simulated. It grows from the scalp between its own wisp and two
// neighbouring ones, its skeleton their drawn skeletons blended by
// `weight` at the root; along the strand the neighbours' share fades and
// the child joins its own wisp (BuildStrandGeometry: the clump), so
// children fill the scalp between wisps without leaving them.
struct ChildStrand {
  std::array<int, 2> neighbour{};  // wisps blended in (near roots; the own wisp if none)
  Eigen::Vector2d weight = Eigen::Vector2d::Zero();  // their shares at the root, sum <= 2/3
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // in the own wisp's cross-section, |o| <= 1
  StrandWander wander;
  Vec3 color = Vec3::Zero();  // linear RGB albedo
};

struct HairModel {
  // Definitions the model was built from (a snapshot stores these).
  GroomDef groom;
  MaterialDef material;
  BodyDef body;

  int nwisp = 0;    // number of wisps
  int nnode = 0;    // nodes per skeleton (root is node 0 of each wisp)
  int nstrand = 0;  // rendered strands per wisp
  int nchild = 0;   // interpolated children per wisp (groom.children_per_wisp), drawn after them
  int NodeCount() const { return nwisp * nnode; }
  // Node i of wisp w lives at index w * nnode + i in every per-node array.
  int Node(int w, int i) const { return w * nnode + i; }

  // --- Per wisp (nwisp) ---
  std::vector<Vec3> root_position;  // root in the head frame, m
  std::vector<Frame> root_frame;    // rest frame of the first segment, head frame
  std::vector<ScalpSection> section;
  std::vector<Vec3> color;  // linear RGB albedo

  // --- Per node (nwisp * nnode); entries for i = 0 (the root) are unused
  //     where the quantity belongs to a segment ---
  std::vector<Vec3> rest_position;         // global skeleton at rest, head frame, m
  std::vector<double> rest_global_length;  // dg0_i of segment i (node i-1 -> i), m
  std::vector<double> local_length;        // dl_i, fixed forever, m
  // (cos psi_i, sin psi_i): direction of the local offset around segment i
  // in its frame's (u, v) plane, psi_i the style angle (once, not per step).
  std::vector<Eigen::Vector2d> style_dir;
  // Rest frame of segment i in the frame of segment i-1: its columns are
  // the t, u, v coefficients of the rest tangent and the two normals
  // (RestBendFrame), so a step turns a parent frame onto the rest
  // direction with one product.
  std::vector<Mat3> rest_bend_frame;
  std::vector<double> dry_mass;           // kg
  std::vector<double> bend_stiffness;     // k_theta = k_phi of segment i, N m / rad (dry)
  std::vector<double> stretch_stiffness;  // k_len of segment i, N / m (dry)
  std::vector<double> drag;               // air drag of node i, N s / m
  std::vector<double> dry_radius;         // DR_i, m
  double wet_radius = 0.0;                // WR = sqrt(n) r, m
  // Density (kg/m^3) that 90% of the hair's mass lies below at rest: the
  // volumetric interaction pushes apart hair denser than this, or than the
  // hair was at rest where it was denser (rest_field).
  double rest_density = 0.0;
  // The hair's density at rest over a grid in the head frame: a captured
  // crown, where strands converge, keeps the density it was captured with,
  // so the rest state is at rest. Cell centres at origin + (i + 1/2) cell.
  struct DensityField {
    Vec3 origin = Vec3::Zero();  // m, head frame
    double cell = 0.0;           // m
    int nx = 0, ny = 0, nz = 0;
    std::vector<float> density;  // kg/m^3, nx * ny * nz, x fastest
    int Index(int i, int j, int k) const { return (k * ny + j) * nx + i; }
  } rest_field;

  // --- Per strand (nwisp * nstrand) ---
  // Offset of each rendered strand inside the cross-section, normalised to the
  // current radius (|offset| <= 1), so strands move inward as the radius shrinks.
  std::vector<Eigen::Vector2d> strand_offset;
  std::vector<Vec3> strand_color;
  // Generated grooms only (empty for imported ones): each strand's own
  // wander about its offset, seeded here so that drawing a frame draws no
  // random number and takes no sine.
  std::vector<StrandWander> strand_wander;
  // Imported grooms only (empty otherwise): each strand slot's offset from
  // the wisp's skeleton at every node, (t, u, v) in its cross-section
  // frame, in units of the current radius (nwisp * nstrand * nnode * 3);
  // NaN for a slot its wisp does not fill (not drawn).
  std::vector<float> strand_node_offset;

  // --- Per child (nwisp * nchild), wisp by wisp ---
  std::vector<ChildStrand> child;
};

// Rest length of global skeleton node n stands for: half of each rest
// global segment at it, m (its drag and its wet film go with it).
inline double RestSpan(const HairModel& m, int n) {
  const int i = n % m.nnode;
  double span = 0.0;
  if (i > 0) span += 0.5 * m.rest_global_length[n];
  if (i + 1 < m.nnode) span += 0.5 * m.rest_global_length[n + 1];
  return span;
}

// Builds a model from definitions. Deterministic in groom.seed.
Status BuildModel(const GroomDef& groom, const MaterialDef& material, const BodyDef& body,
                  HairModel* out);

}  // namespace hairsim
