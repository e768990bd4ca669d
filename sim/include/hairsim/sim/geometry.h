// Rendered strands out of the simulation: every strand as a smooth
// Catmull-Rom curve along its wisp's local skeleton, about its seeded
// offset inside the current cross-section. Plain arrays, no GL.
#pragma once

#include <vector>

namespace hairsim {

struct HairModel;
struct HairState;
class ThreadPool;

struct StrandGeometry {
  int strand_count = 0;
  int strands_per_wisp = 1;     // a wisp's strands are consecutive, its children included
  int children_per_wisp = 0;    // the last of a wisp's strands that are interpolated children
  int verts_per_strand = 0;     // (nnode - 1) * subdivisions + 1
  std::vector<float> position;  // strand_count * verts_per_strand * 3, m
  std::vector<float> wetness;   // per vertex, [0, 1]
  std::vector<float> radius;    // per strand, m
  std::vector<float> color;     // per strand, linear RGB albedo (3 per strand)
};

// How far a strand strays from its fixed offset (decisions; see
// BuildStrandGeometry): slow waves across the wisp of up to kStrandJitter
// of its radius on each axis, and frizz, up to kStrandFrizz from the curve
// at the tip (m), growing with the square of the distance along the strand
// and gone where the hair is wet.
inline constexpr double kStrandJitter = 0.3;
inline constexpr double kStrandFrizz = 0.003;

// Children (model.h's ChildStrand, decision): the neighbours' share of a
// child's skeleton falls as (1 - u / span)^2 along the strand (u from 0 at
// the root to 1 at the tip) and is gone past span, so children cover the
// scalp between wisps and clump into their own wisp towards the tips.
// Water (and product) clump hair: span falls from kChildSpanDry to
// kChildSpanWet with the wetness (or fixative) of the node.
inline constexpr double kChildSpanDry = 0.6;
inline constexpr double kChildSpanWet = 0.2;

// subdivisions >= 1 curve samples per local segment. Each wisp's
// model.nstrand strands, then its model.nchild children. Where fixative bonds
// wisps they are drawn toward each other and their strands closer
// together, so treated hair reads as bundles.
// children false: the wisps' own strands only (a view that draws no
// children need not build them: children_per_wisp is then 0).
// wisp_stride (optional, one per wisp): only wisp w's strands k with k %
// wisp_stride[w] == 0 are built, and its children only at stride 1; the
// others get radius 0 and no positions (a view whose level of detail
// draws no more of them: WispStrides).
void BuildStrandGeometry(const HairModel& model, const HairState& state, int subdivisions,
                         ThreadPool* pool, StrandGeometry* out, bool children = true,
                         const std::vector<int>* wisp_stride = nullptr);

}  // namespace hairsim
