// A small fixed pool of worker threads owned by whoever steps a session (no
// global pool). ParallelFor splits [0, n) into contiguous chunks; callers
// write only to per-item outputs, so results do not depend on thread count.
// ParallelForBlocks hands out blocks as threads free up.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hairsim {

class ThreadPool {
 public:
  // threads <= 1 runs everything on the calling thread.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()) + 1; }

  // Calls fn(begin, end, chunk) for `chunks()` contiguous pieces of [0, n)
  // (chunk in [0, threads)), and returns when all are done.
  void ParallelFor(int n, const std::function<void(int, int, int)>& fn);

 private:
  void WorkerLoop(int index);

  std::vector<std::thread> workers_;
  // A job is published by writing job_ and job_n_, then bumping generation_
  // under mutex_ (a sleeping worker cannot miss it). Workers and the caller
  // spin ~50 us before sleeping on the condition variables: a step hands
  // out ~8 jobs a few hundred microseconds apart, and a wake from sleep
  // costs more than the spin (docs/PERFORMANCE.md).
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int, int, int)>* job_ = nullptr;
  int job_n_ = 0;
  std::atomic<uint64_t> generation_{0};
  std::atomic<int> pending_{0};  // workers still on the current job
  std::atomic<bool> stop_{false};
};

// Runs fn over [0, n) on `pool` when given, else serially.
inline void ParallelFor(ThreadPool* pool, int n, const std::function<void(int, int, int)>& fn) {
  if (pool != nullptr && pool->threads() > 1 && n > 1) {
    pool->ParallelFor(n, fn);
  } else if (n > 0) {
    fn(0, n, 0);
  }
}

// Calls fn(begin, end, thread) for [0, n) in blocks of `block` items, each
// thread taking the next free block, for work whose cost varies along the
// range (a thread no longer waits on another's heavier half). Which thread
// gets which block varies from run to run, so only for work whose results
// do not depend on it: per-item outputs, or integer sums per thread.
void ParallelForBlocks(ThreadPool* pool, int n, int block,
                       const std::function<void(int, int, int)>& fn);

}  // namespace hairsim
