// The GL backend: draws a RenderScene into an RGBA8 image.
//
// Hair is drawn by compute-shader strand rasterization (as in Frostbite's
// strand hair), which is ~4x faster than triangle
// ribbons on llvmpipe and which is the fast path on GPUs too:
//   1. opacity shadow map: strands splatted from the key light into K depth
//      slices (bilinear splats a texel apart, integer atomics), then a
//      prefix sum along each texel;
//   2. body: triangles through the regular pipeline (4x MSAA), lit and
//      shadowed by the body's light depth map and the hair opacity map;
//   3. hair shade: Kajiya-Kay at each segment's ends (one shadow lookup at
//      its middle), interpolated along it;
//      per fragment a weight falling off with depth behind the frame's
//      nearest hair, summed with integer atomics together with the optical
//      depth for coverage (four per fragment: weight and optical depth share
//      a word of two 16-bit sums with carry counts); sub-pixel strands add
//      their coverage as opacity. The walk visits only pixel centres inside
//      each segment's coverage band;
//   4. composite over the body and background, sRGB encode, read back.
// Integer atomics are associative, so an image does not depend on the order
// threads run in: the same scene gives the same bytes.
//
// On a software rasterizer (llvmpipe) passes 1 and 3 run as C++ instead
// (strand_raster.h: the same walk and sums, per-thread buffers instead of
// atomics), with the body depth read back for them and their sums uploaded
// for the composite; the two paths' images differ by rounding only.
#pragma once

#include <memory>

#include "hairsim/renderer/scene.h"

namespace hairsim {

// Which code draws the strand passes (1 and 3). The compute shaders are the
// fast path on a GPU; on a software rasterizer (Mesa llvmpipe) the same
// walk in C++ (strand_raster.h) is faster, since there every atomic of a
// compute shader runs lane by lane.
enum class StrandPath { kAuto, kCompute, kCpu };

struct GlRendererOptions {
  StrandPath strands = StrandPath::kAuto;  // kAuto: kCpu on llvmpipe or softpipe
  int cpu_threads = 0;                     // for kCpu; 0: one per hardware thread
};

struct RenderTimings {
  double upload_ms = 0, shadow_ms = 0, body_ms = 0, hair_ms = 0, composite_ms = 0, readback_ms = 0,
         total_ms = 0;
  int strand_stride = 1;  // the frame drew every strand_stride-th strand (level of detail)
  // False when the body was not drawn: the camera, frame size, light and
  // body were those of the renderer's last frame, whose body it kept.
  bool body_drawn = true;
};

class GlRenderer {
 public:
  // Needs a current OpenGL 4.5 context on the calling thread; compiles shaders.
  static Status Create(std::unique_ptr<GlRenderer>* out, const GlRendererOptions& options = {});
  ~GlRenderer();  // frees GL objects; the context must still be current
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  Status Render(const RenderScene& scene, Image* out, RenderTimings* timings);
  // Whether the next Render of `scene` would keep the body of the last
  // frame (RenderTimings::body_drawn false). Needs no GL context.
  bool KeepsBodyOf(const RenderScene& scene) const;
  StrandPath strand_path() const;  // kCompute or kCpu, as resolved at Create

  struct Impl;

 private:
  GlRenderer() = default;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hairsim
