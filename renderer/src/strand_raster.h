// The strand passes of the GL backend (opacity map and hair shading, see
// gl_renderer.h) in plain C++ for software OpenGL. On llvmpipe a compute
// shader does each scattered atomic lane by lane (four per fragment),
// while here a thread adds into its own buffer, about twice as fast
// (docs/PERFORMANCE.md). The math follows shaders.h step for step (same
// walk, same coverage, same integer sums, same composite), so both
// backends give nearly the same image; the walk is strand_walk.h, the
// light strand_lighting.h and hair_shading.h.
//
// Threads split the strands; each sums into its own buffer and the
// buffers are added as the frame is composited. Integer sums do not depend
// on order, so the result is the same for any thread count.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "hairsim/renderer/scene.h"

namespace hairsim {

class ThreadPool;
struct BodyLight;

// Pixels are tracked in runs of kPixelRun along the linear pixel index
// (row by row, across row ends): where hair was added (Shade) and where the
// body has light (BodyLight::runs), so Composite touches the sums and the
// body's light only there. 16: one run is 1.25 KB of sums, and a 640-pixel
// row is 40 runs.
inline constexpr int kPixelRunShift = 4;
inline constexpr int kPixelRun = 1 << kPixelRunShift;
inline size_t PixelRuns(size_t pixels) {
  return (pixels + kPixelRun - 1) >> kPixelRunShift;
}

// A view the strands are walked in: the camera or the key light.
struct StrandView {
  Eigen::Matrix4f view_proj, view;
  int width = 0, height = 0;  // pixels (the shadow map's size for the light)
  float px_per_m = 0;         // at unit view depth (perspective) or everywhere (ortho)
  bool ortho = false;
  float width_scale = 1;
  const float* radius = nullptr;   // per strand as drawn (level of detail), m; 0: not drawn
  float taper = 0, tip_width = 1;  // HairShading's
};

// The opacity shadow map's inputs to hair shading.
struct StrandShadow {
  bool enabled = false;
  Eigen::Matrix4f light_view_proj;       // the opacity map's view
  Eigen::Matrix4f body_light_view_proj;  // the body's depth map's (the body's bounds only)
  int size = 0, slices = 0;
  const uint32_t* opacity = nullptr;  // size^2 * slices, prefix-summed, alpha * 1024
  const float* body_depth = nullptr;  // body_size^2, the body's depth from the light, [0, 1]
  int body_size = 0;
};

struct StrandShadeInputs {
  const float* body_depth = nullptr;  // width * height, camera depth [0, 1], rows bottom up
  Vec3 eye, light_dir, light_color;
  double ambient = 0;
  HairShading shading;
  double layer = 0.03;  // depth over which weights fall by e, m
  double zref = 0;      // view depth of the nearest hair, m
  StrandShadow shadow;
};

class StrandRaster {
 public:
  // lanes: thin segments walked eight at a time where the build has AVX2
  // (strand_walk8.h); false: one at a time, the code the lanes must match
  // bit for bit (strand_lanes_test).
  explicit StrandRaster(int threads, bool lanes = true);
  ~StrandRaster();

  // Pass 1a + 1b: strands splatted into `slices` depth layers of the light's
  // view (alpha * 1024 per unit of covered area), then summed along each
  // texel. out: width * height * slices words.
  void Opacity(const StrandGeometry& g, const StrandView& light, const HairShading& sh, int slices,
               std::vector<uint32_t>* out);

  // Pass 3: shaded, weighted fragments summed per pixel (r, g, b, weight,
  // optical depth), kept here for Composite.
  void Shade(const StrandGeometry& g, const StrandView& camera, const StrandShadeInputs& in);

  // Pass 4 after Shade, as kComposite: the hair's sums over the body
  // (BodyUnder) and the background, into out (sRGB RGBA8, body.width *
  // body.height * 4, rows top down); `transparent`: no background, alpha
  // the coverage and colour straight (RenderScene::transparent). Saves
  // uploading the sums and a GL pass on llvmpipe.
  void Composite(const BodyLight& body, const Vec3& background, bool transparent, uint8_t* out);

  // The last Shade's sums per pixel (kSums words each: r, g, b, weight,
  // optical depth), added over the threads' buffers: what Composite reads.
  std::vector<uint32_t> Sums() const;

  // The passes' threads, lent to the renderer's own per-strand loops.
  ThreadPool* pool() { return pool_.get(); }

  // Gives the threads' sum buffers back to the system (after a large frame).
  void ReleaseScratch() {
    std::vector<SumBuffer>().swap(opacity_sums_);
    std::vector<SumBuffer>().swap(shade_sums_);
  }

 private:
  // One thread's sums for a pass. Kept zero between frames: the reader
  // (Opacity's prefix, Composite) clears what it reads, so a pass zeroes a
  // buffer whole only where it was not read since it was last filled
  // (`clean` false), e.g. after Sums() or a frame that stopped.
  struct SumBuffer {
    std::vector<uint32_t> words;
    // Per run of kPixelRun pixels (Shade, linear index) or texels
    // (Opacity, index within a slice), nonzero where a fragment or splat
    // was added, so the reader reads and clears only those.
    std::vector<uint8_t> runs;
    bool filled = false;  // took a block in the last pass
    bool clean = true;    // every word and run is zero
  };
  // Calls fn(s0, s1, thread, buffer) for blocks of strands, each thread
  // taking the next free block and adding into its own buffer of `sums`
  // (`words` words and `runs` run marks, zero before the thread's first
  // block). Which thread takes which block varies from run to run; the sums
  // do not (integer additions), so neither does the frame. Blocks, not
  // contiguous halves: one side of the head often holds most of the drawn
  // hair.
  template <typename Fn>
  void ForEachStrandBlock(std::vector<SumBuffer>* sums, int strands, size_t words, size_t runs,
                          Fn&& fn);
  // The buffers of `sums` that took strands in the last pass.
  static std::vector<SumBuffer*> Filled(std::vector<SumBuffer>* sums);
  std::unique_ptr<ThreadPool> pool_;
  [[maybe_unused]] bool lanes_;          // read only where the build has the lanes
  std::vector<SumBuffer> opacity_sums_;  // one per thread, Opacity's
  std::vector<SumBuffer> shade_sums_;    // one per thread, Shade's (Composite reads them)
  std::vector<uint8_t> hair_runs_;       // Composite's: the runs any thread marked
  std::vector<float> body_tiles_;        // nearest, farthest body depth per 8x8 tile (Shade)
};

}  // namespace hairsim
