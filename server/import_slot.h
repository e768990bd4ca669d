// One of the few snapshot imports and groom-file imports that may hold
// their bytes and build a model beside the sessions at once
// (ServiceLimits::max_concurrent_imports), given back when it goes.
#pragma once

#include <grpcpp/support/status.h>

#include <atomic>
#include <string>

namespace hairsim {

class ImportSlot {
 public:
  ImportSlot(std::atomic<int>* held, int most) : held_(held), taken_(held->fetch_add(1) < most) {
    if (!taken_) --*held_;
  }
  ~ImportSlot() {
    if (taken_) --*held_;
  }
  ImportSlot(const ImportSlot&) = delete;
  ImportSlot& operator=(const ImportSlot&) = delete;
  bool taken() const { return taken_; }
  // RESOURCE_EXHAUSTED naming `field` when not taken.
  grpc::Status Refusal(const std::string& field, int most) const {
    if (taken_) return grpc::Status::OK;
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            field + ": " + std::to_string(most) + " uploads or imports are in progress; retry"};
  }

 private:
  std::atomic<int>* held_;
  bool taken_;
};

}  // namespace hairsim
