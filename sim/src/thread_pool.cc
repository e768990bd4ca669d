#include "hairsim/sim/thread_pool.h"

#include <algorithm>
#include <atomic>

namespace hairsim {

ThreadPool::ThreadPool(int threads) {
  for (int i = 1; i < threads; ++i) workers_.emplace_back([this, i] { WorkerLoop(i); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& t : workers_) t.join();
}

// Chunk c of n items split into k contiguous pieces.
static void ChunkRange(int n, int k, int c, int* begin, int* end) {
  *begin = static_cast<int>(static_cast<int64_t>(n) * c / k);
  *end = static_cast<int>(static_cast<int64_t>(n) * (c + 1) / k);
}

void ThreadPool::ParallelFor(int n, const std::function<void(int, int, int)>& fn) {
  const int k = threads();
  {
    std::lock_guard<std::mutex> lock(mutex_);
    job_ = &fn;
    job_n_ = n;
    pending_ = k - 1;
    ++generation_;
  }
  start_cv_.notify_all();
  int b, e;
  ChunkRange(n, k, 0, &b, &e);
  if (b < e) fn(b, e, 0);
  std::unique_lock<std::mutex> lock(mutex_);
  done_cv_.wait(lock, [this] { return pending_ == 0; });
  job_ = nullptr;
}

void ThreadPool::WorkerLoop(int index) {
  uint64_t seen = 0;
  for (;;) {
    const std::function<void(int, int, int)>* job;
    int n;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
      n = job_n_;
    }
    int b, e;
    ChunkRange(n, threads(), index, &b, &e);
    if (b < e) (*job)(b, e, index);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (--pending_ == 0) done_cv_.notify_one();
    }
  }
}

void ParallelForBlocks(ThreadPool* pool, int n, int block,
                       const std::function<void(int, int, int)>& fn) {
  block = std::max(1, block);
  const int threads = pool != nullptr ? pool->threads() : 1;
  if (threads <= 1 || n <= block) {
    for (int b = 0; b < n; b += block) fn(b, std::min(b + block, n), 0);
    return;
  }
  std::atomic<int> next{0};
  pool->ParallelFor(threads, [&](int, int, int thread) {
    for (int b = next.fetch_add(block); b < n; b = next.fetch_add(block))
      fn(b, std::min(b + block, n), thread);
  });
}

}  // namespace hairsim
