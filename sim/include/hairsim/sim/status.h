// Status returned by the core. The core knows nothing of gRPC; the service
// maps these codes onto grpc::StatusCode at its boundary.
#pragma once

#include <string>
#include <utility>

namespace hairsim {

enum class StatusCode {
  kOk,
  kInvalidArgument,
  kNotFound,
  kResourceExhausted,
  kFailedPrecondition,
  kInternal,
  kUnavailable,
  kAlreadyExists,
  kDeadlineExceeded,
  kCancelled
};

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status Ok() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string m) {
  return {StatusCode::kInvalidArgument, std::move(m)};
}

}  // namespace hairsim
