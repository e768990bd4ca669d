// Calls that hold a server thread for as long as the client likes (a
// followed job's frames, a groom upload), counted per tenant and in all:
// the sync server has 256 threads (main.cc), and health must always find
// one. A LongCall is one such call's place, given back when it goes.
#pragma once

#include <map>
#include <mutex>
#include <string>

#include <grpcpp/support/status.h>

namespace hairsim {

class LongCalls {
 public:
  LongCalls(int per_tenant, int in_all) : per_tenant_(per_tenant), in_all_(in_all) {}
  int per_tenant() const { return per_tenant_; }
  int in_all() const { return in_all_; }

  class LongCall {
   public:
    // RESOURCE_EXHAUSTED naming `what` and the limit when no place is free.
    LongCall(LongCalls* calls, const std::string& tenant, const std::string& what);
    ~LongCall();
    LongCall(const LongCall&) = delete;
    LongCall& operator=(const LongCall&) = delete;
    const grpc::Status& status() const { return status_; }

   private:
    LongCalls* calls_;
    std::string tenant_;
    grpc::Status status_;
  };

 private:
  const int per_tenant_, in_all_;
  std::mutex mu_;
  std::map<std::string, int> open_;  // per tenant
  int total_ = 0;
};

inline LongCalls::LongCall::LongCall(LongCalls* calls, const std::string& tenant,
                                     const std::string& what)
    : calls_(calls), tenant_(tenant) {
  std::lock_guard<std::mutex> lock(calls_->mu_);
  int& mine = calls_->open_[tenant_];
  if (mine >= calls_->per_tenant_) {
    status_ = {grpc::StatusCode::RESOURCE_EXHAUSTED,
               what + ": " + std::to_string(mine) +
                   " followed job frames and uploads are open for this tenant, at most " +
                   std::to_string(calls_->per_tenant_) + "; close one or retry"};
  } else if (calls_->total_ >= calls_->in_all_) {
    status_ = {grpc::StatusCode::RESOURCE_EXHAUSTED,
               what + ": " + std::to_string(calls_->total_) +
                   " followed job frames and uploads are open on this server, at most " +
                   std::to_string(calls_->in_all_) + "; retry"};
  } else {
    ++mine;
    ++calls_->total_;
    return;
  }
  if (mine == 0) calls_->open_.erase(tenant_);
  calls_ = nullptr;
}

inline LongCalls::LongCall::~LongCall() {
  if (calls_ == nullptr) return;
  std::lock_guard<std::mutex> lock(calls_->mu_);
  if (--calls_->open_[tenant_] == 0) calls_->open_.erase(tenant_);
  --calls_->total_;
}

}  // namespace hairsim
