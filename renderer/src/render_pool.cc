#include "hairsim/renderer/render_pool.h"

#include <algorithm>

#include "hairsim/renderer/egl_context.h"
#include "lock_if.h"

namespace hairsim {

Status RenderPool::Create(int contexts, const std::string& platform,
                          std::unique_ptr<RenderPool>* out, const GlRendererOptions& options) {
  if (contexts < 1 || contexts > 64) return InvalidArgument("render contexts: must be in [1, 64]");
  std::unique_ptr<RenderPool> pool(new RenderPool());
  GlRendererOptions shared = options;
  shared.software_driver_lock = &pool->driver_lock_;
  for (int i = 0; i < contexts; ++i) {
    auto slot = std::make_unique<Slot>();
    if (Status s = EglContext::Create(platform, &slot->context); !s.ok()) return s;
    if (Status s = slot->context->MakeCurrent(); !s.ok()) return s;
    Status s = GlRenderer::Create(&slot->renderer, shared);
    slot->context->Release();
    if (!s.ok()) return s;
    pool->description_ = slot->context->description();
    pool->slots_.push_back(std::move(slot));
  }
  *out = std::move(pool);
  return Status::Ok();
}

RenderPool::~RenderPool() {
  // GL objects die with a current context.
  for (auto& slot : slots_) {
    if (slot->context->MakeCurrent().ok()) {
      slot->renderer.reset();
      slot->context->Release();
    }
  }
}

size_t RenderPool::pixels_in_flight() {
  std::lock_guard<std::mutex> lock(mutex_);
  return pixels_in_flight_;
}

Status RenderPool::Render(const RenderScene& scene, Image* out, RenderTimings* timings,
                          std::chrono::milliseconds wait, const std::function<bool()>& cancelled) {
  Slot* slot = nullptr;
  const size_t pixels = static_cast<size_t>(std::max(scene.width, 0)) *
                        static_cast<size_t>(std::max(scene.height, 0));
  {
    std::unique_lock<std::mutex> lock(mutex_);
    auto find = [&] {
      if (pixels_in_flight_ + pixels > kPixelsInFlight) return false;
      // One that keeps the body, else the one longest unused (the others
      // may keep other sessions' bodies).
      for (auto& s : slots_)
        if (!s->busy && (slot == nullptr || s->last_used < slot->last_used)) slot = s.get();
      for (auto& s : slots_)
        if (!s->busy && s->renderer->KeepsBodyOf(scene)) slot = s.get();
      return slot != nullptr;
    };
    // Waits in slices of kCancelPoll, so a caller that has gone is let go
    // within one.
    const auto deadline = std::chrono::steady_clock::now() + wait;
    while (!find()) {
      if (cancelled && cancelled())
        return {StatusCode::kCancelled, "render: cancelled while waiting for a render context"};
      const auto now = std::chrono::steady_clock::now();
      if (now >= deadline)
        return {StatusCode::kResourceExhausted, "render: all render contexts are busy"};
      freed_.wait_until(lock, std::min(deadline, now + kCancelPoll));
    }
    slot->busy = true;
    slot->last_used = ++renders_;
    pixels_in_flight_ += pixels;
  }
  // Making a context current or releasing it flushes the one released,
  // a GL call as any other under the driver's lock (GlRenderer::Render
  // takes it itself).
  std::mutex* driver = slot->renderer->driver_lock();
  Status s;
  {
    auto held = LockIf(driver);
    s = slot->context->MakeCurrent();
  }
  if (s.ok()) s = slot->renderer->Render(scene, out, timings);
  {
    auto held = LockIf(driver);
    slot->context->Release();
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    slot->busy = false;
    pixels_in_flight_ -= pixels;
  }
  freed_.notify_all();  // a waiting frame may need the pixels, not only the slot
  return s;
}

}  // namespace hairsim
