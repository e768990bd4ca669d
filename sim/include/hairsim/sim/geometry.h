// Rendered strands out of the simulation: every strand as a smooth
// Catmull-Rom curve along its wisp's local skeleton, at its fixed offset
// inside the current cross-section. Plain arrays, no GL.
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

// subdivisions >= 1 curve samples per local segment.
void BuildStrandGeometry(const HairModel& model, const HairState& state, int subdivisions,
                         ThreadPool* pool, StrandGeometry* out);

}  // namespace hairsim
