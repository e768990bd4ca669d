// One byte budget for the memory the server holds that grows with use,
// sized from the pod's limit (hairsimd --memory-budget, docs/DEPLOY.md):
//   - each session: its model and state (SessionBytes) and
//     its step scratch (StepWorkspace::ScratchBytes, growing with touching
//     pairs), re-measured after every step;
//   - each session's render buffers, while it keeps them;
//   - each frame being rendered (kRenderBytesPerPixel a pixel).
// What does not fit is refused (a session, a frame: RESOURCE_EXHAUSTED) or
// not kept (scratch and render buffers are given back after use), so the
// pod is never killed for memory and every session on it lost.
#pragma once

#include <cstdint>
#include <mutex>

namespace hairsim {

// Model and state of a session, a node (measured: ~1.2 KB), and a drawn
// strand's seeds in the model (wander, offset and colour; a child's
// neighbours and weights too: at most ~180 bytes).
inline constexpr int64_t kSessionBytesPerNode = 1200;
inline constexpr int64_t kSessionBytesPerStrand = 180;
inline int64_t SessionBytes(int64_t nodes, int64_t strands) {
  return nodes * kSessionBytesPerNode + strands * kSessionBytesPerStrand;
}
// A step's scratch a node before it is measured (figure 5's ~80k touching
// pairs: ~2.4 KB a node).
inline constexpr int64_t kScratchBytesPerNode = 2500;
// A frame while it renders on the C++ strand path, a pixel (the threads'
// sums, the body's read-backs, the GL targets; measured ~130).
inline constexpr int64_t kRenderBytesPerPixel = 130;

class MemoryBudget {
 public:
  explicit MemoryBudget(int64_t bytes) : limit_(bytes) {}
  MemoryBudget(const MemoryBudget&) = delete;
  MemoryBudget& operator=(const MemoryBudget&) = delete;

  // Bytes held from a budget until it is destroyed or resized; move only.
  class Reservation {
   public:
    Reservation() = default;
    Reservation(Reservation&& o) noexcept : budget_(o.budget_), bytes_(o.bytes_) {
      o.budget_ = nullptr, o.bytes_ = 0;
    }
    Reservation& operator=(Reservation&& o) noexcept;
    ~Reservation() { Release(); }
    // To `bytes`: false, holding what it held, when the growth does not fit.
    bool Resize(int64_t bytes);
    void Release();
    int64_t bytes() const { return bytes_; }

   private:
    friend class MemoryBudget;
    MemoryBudget* budget_ = nullptr;
    int64_t bytes_ = 0;
  };

  // A reservation of `bytes`, or false (and *out untouched) when it does
  // not fit.
  bool Reserve(int64_t bytes, Reservation* out);
  int64_t used();
  int64_t limit() const { return limit_; }

 private:
  bool Change(int64_t delta);  // false, changing nothing, when a growth does not fit
  const int64_t limit_;
  std::mutex mu_;
  int64_t used_ = 0;
};

}  // namespace hairsim
