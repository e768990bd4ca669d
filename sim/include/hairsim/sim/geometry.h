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
  int strands_per_wisp = 1;     // a wisp's strands are consecutive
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

// subdivisions >= 1 curve samples per local segment. Where fixative bonds
// wisps they are drawn toward each other and their strands closer
// together, so treated hair reads as bundles.
void BuildStrandGeometry(const HairModel& model, const HairState& state, int subdivisions,
                         ThreadPool* pool, StrandGeometry* out);

}  // namespace hairsim
