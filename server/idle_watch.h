// Cancels calls that go quiet: a client-streaming call (a groom upload)
// whose next message does not come within `idle` is cancelled with
// ServerContext::TryCancel, so that its blocked Read returns and the
// call gives back its thread and import slot. One thread a watch.
#pragma once

#include <grpcpp/server_context.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <mutex>
#include <thread>

namespace hairsim {

class IdleWatch {
 public:
  using Clock = std::chrono::steady_clock;
  explicit IdleWatch(Clock::duration idle);
  ~IdleWatch();
  IdleWatch(const IdleWatch&) = delete;
  IdleWatch& operator=(const IdleWatch&) = delete;
  Clock::duration idle() const { return idle_; }

  // A call watched from now until it goes; Touch on each message.
  class Watched {
   public:
    Watched(IdleWatch* watch, grpc::ServerContext* ctx);
    ~Watched();
    Watched(const Watched&) = delete;
    Watched& operator=(const Watched&) = delete;
    void Touch();
    bool timed_out() const;  // the watch cancelled the call

   private:
    IdleWatch* watch_;
    uint64_t id_;
  };

 private:
  struct Entry {
    grpc::ServerContext* ctx;
    Clock::time_point last;
    bool cancelled = false;
  };
  void Run();
  const Clock::duration idle_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  uint64_t next_ = 0;
  std::map<uint64_t, Entry> entries_;
  std::thread thread_;
};

}  // namespace hairsim
