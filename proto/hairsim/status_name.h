// The name of a gRPC status code as the gRPC documentation spells it
// ("NOT_FOUND"), for hairctl's errors and the server's log and metrics.
#pragma once

#include <grpcpp/support/status.h>

namespace hairsim {

inline const char* StatusCodeName(grpc::StatusCode code) {
  static const char* const kNames[] = {"OK",
                                       "CANCELLED",
                                       "UNKNOWN",
                                       "INVALID_ARGUMENT",
                                       "DEADLINE_EXCEEDED",
                                       "NOT_FOUND",
                                       "ALREADY_EXISTS",
                                       "PERMISSION_DENIED",
                                       "RESOURCE_EXHAUSTED",
                                       "FAILED_PRECONDITION",
                                       "ABORTED",
                                       "OUT_OF_RANGE",
                                       "UNIMPLEMENTED",
                                       "INTERNAL",
                                       "UNAVAILABLE",
                                       "DATA_LOSS",
                                       "UNAUTHENTICATED"};
  const int k = static_cast<int>(code);
  return k >= 0 && k < 17 ? kNames[k] : "UNKNOWN";
}

}  // namespace hairsim
