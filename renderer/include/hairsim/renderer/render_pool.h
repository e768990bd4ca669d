// A small pool of (EGL context, GL renderer) pairs, so that several sessions
// can render at once, each on its own context. A render borrows one, makes it
// current on the calling thread, draws, and gives it back. On a software
// rasterizer the contexts take turns for their GL calls (one lock, see
// GlRendererOptions::software_driver_lock); their C++ strand passes, most
// of a frame, still run at once. Two pools in one process would not share
// that lock: a process has one.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "hairsim/renderer/gl_renderer.h"

namespace hairsim {

class EglContext;

class RenderPool {
 public:
  // Creates `contexts` contexts on `platform` ("auto", "device", "surfaceless").
  static Status Create(int contexts, const std::string& platform, std::unique_ptr<RenderPool>* out,
                       const GlRendererOptions& options = {});
  ~RenderPool();

  // Renders on a free context, one that keeps this scene's body if any
  // (GlRenderer::KeepsBodyOf: a session's frames go back to the context
  // that drew its last one), waiting up to `wait` for one;
  // RESOURCE_EXHAUSTED when none frees up in time, CANCELLED as soon as
  // `cancelled` (polled every kCancelPoll while waiting) says the caller
  // has gone. Frames in flight hold at
  // most kPixelsInFlight pixels together: a frame holds ~130 bytes a pixel
  // while it renders on the C++ path, and two 4096x4096 frames at once
  // would take 4.4 GB. The largest frame still starts beside any frame of
  // up to 2560x1600, so a stream of small frames does not hold it off.
  Status Render(const RenderScene& scene, Image* out, RenderTimings* timings,
                std::chrono::milliseconds wait = std::chrono::seconds(30),
                const std::function<bool()>& cancelled = nullptr);

  static constexpr size_t kPixelsInFlight = 4096 * 4096 + 2560 * 1600;
  static constexpr std::chrono::milliseconds kCancelPoll{20};

  int size() const { return static_cast<int>(slots_.size()); }
  size_t pixels_in_flight();  // of the frames rendering now
  const std::string& description() const { return description_; }

 private:
  struct Slot {
    std::unique_ptr<EglContext> context;
    std::unique_ptr<GlRenderer> renderer;
    bool busy = false;
    uint64_t last_used = 0;  // renders_ when it last started a frame
  };
  RenderPool() = default;
  std::mutex driver_lock_;  // GlRendererOptions::software_driver_lock, for every context
  std::vector<std::unique_ptr<Slot>> slots_;
  size_t pixels_in_flight_ = 0;
  uint64_t renders_ = 0;  // frames started
  std::mutex mutex_;
  std::condition_variable freed_;
  std::string description_;
};

}  // namespace hairsim
