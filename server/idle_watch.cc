#include "idle_watch.h"

#include <algorithm>

namespace hairsim {

IdleWatch::IdleWatch(Clock::duration idle) : idle_(idle), thread_([this] { Run(); }) {}

IdleWatch::~IdleWatch() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

// Every quarter of `idle` (at most a second): each call quiet for longer
// than `idle` is cancelled, once.
void IdleWatch::Run() {
  const Clock::duration tick = std::min<Clock::duration>(idle_ / 4, std::chrono::seconds(1));
  std::unique_lock<std::mutex> lock(mu_);
  while (!cv_.wait_for(lock, tick, [&] { return stop_; })) {
    const Clock::time_point now = Clock::now();
    for (auto& [id, e] : entries_)
      if (!e.cancelled && now - e.last > idle_) {
        e.cancelled = true;
        e.ctx->TryCancel();
      }
  }
}

IdleWatch::Watched::Watched(IdleWatch* watch, grpc::ServerContext* ctx) : watch_(watch) {
  std::lock_guard<std::mutex> lock(watch_->mu_);
  id_ = watch_->next_++;
  watch_->entries_[id_] = Entry{ctx, Clock::now()};
}

IdleWatch::Watched::~Watched() {
  std::lock_guard<std::mutex> lock(watch_->mu_);
  watch_->entries_.erase(id_);
}

void IdleWatch::Watched::Touch() {
  std::lock_guard<std::mutex> lock(watch_->mu_);
  watch_->entries_[id_].last = Clock::now();
}

bool IdleWatch::Watched::timed_out() const {
  std::lock_guard<std::mutex> lock(watch_->mu_);
  return watch_->entries_.at(id_).cancelled;
}

}  // namespace hairsim
