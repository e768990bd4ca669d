// The GL backend: draws a RenderScene into an RGBA8 image.
//
// Hair is drawn by compute-shader strand rasterization (as in Frostbite's
// strand hair), which is ~4x faster than triangle
// ribbons on llvmpipe and which is the fast path on GPUs too:
//   1. body: triangles through the regular pipeline (4x MSAA), its
//      ambient and its direct light under its own shadow (the body's
//      depth map from the light), kept while the body and view stay;
//   2. opacity shadow map: strands splatted from the key light into K depth
//      slices (bilinear splats a texel apart, integer atomics), then a
//      prefix sum along each texel;
//   3. hair shade: Kajiya-Kay at each segment's ends (one shadow lookup at
//      its middle), interpolated along it;
//      per fragment a weight falling off with depth behind the frame's
//      nearest hair, summed with integer atomics together with the optical
//      depth for coverage (four per fragment: weight and optical depth share
//      a word of two 16-bit sums with carry counts); sub-pixel strands add
//      their coverage as opacity. The walk visits only pixel centres inside
//      each segment's coverage band;
//   4. composite over the body and background (the body's direct light
//      times the hair's transmittance there), sRGB encode, read back.
// Integer atomics are associative, so an image does not depend on the order
// threads run in: the same scene gives the same bytes.
//
// On a software rasterizer (llvmpipe) passes 2 and 3 run as C++ instead
// (strand_raster.h: the same walk and sums, per-thread buffers instead of
// atomics), with the body's targets read back for them and the composite
// in C++ too; the two paths' images differ by rounding only.
#pragma once

#include <memory>
#include <mutex>

#include "hairsim/renderer/scene.h"

namespace hairsim {

// Which code draws the strand passes (2 and 3). The compute shaders are the
// fast path on a GPU; on a software rasterizer (Mesa llvmpipe) the same
// walk in C++ (strand_raster.h) is faster, since there every atomic of a
// compute shader runs lane by lane.
enum class StrandPath { kAuto, kCompute, kCpu };

struct GlRendererOptions {
  StrandPath strands = StrandPath::kAuto;  // kAuto: kCpu on llvmpipe or softpipe
  int cpu_threads = 0;                     // for kCpu; 0: one per hardware thread
  // Contexts of one process on a software rasterizer share its driver, and
  // Mesa's llvmpipe is not safe for two of them calling GL at once: a
  // read-back on one walks every context's framebuffer and queued scenes
  // without their locks (llvmpipe_flush_resource, Mesa 22), and crashes
  // when another context frees them meanwhile. There the renderer holds
  // this lock for its GL calls and lets it go for its C++ passes, and so
  // must whoever makes its context current or releases it (driver_lock).
  // Ignored on other drivers. RenderPool shares one among its contexts.
  std::mutex* software_driver_lock = nullptr;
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
  // The lock held for GL calls on this context: the options'
  // software_driver_lock on a software rasterizer, else null.
  std::mutex* driver_lock() const;

  struct Impl;

 private:
  GlRenderer() = default;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hairsim
