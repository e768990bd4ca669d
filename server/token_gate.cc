#include "token_gate.h"

#include <string>
#include <string_view>

#include "tenants.h"

namespace hairsim {

grpc::Status TokenGate::Process(const InputMetadata& metadata, grpc::AuthContext*, OutputMetadata*,
                                OutputMetadata*) {
  // Open to probes and tools: health, and reflection (whose requests are
  // strings, decoded no larger than they were sent).
  constexpr std::string_view kOpen[] = {"/grpc.health.v1.Health/",
                                        "/grpc.reflection.v1alpha.ServerReflection/"};
  if (const auto path = metadata.find(":path"); path != metadata.end()) {
    const std::string_view p(path->second.data(), path->second.size());
    for (const std::string_view open : kOpen)
      if (p.substr(0, open.size()) == open) return grpc::Status::OK;
  }
  const auto auth = metadata.find("authorization");
  Tenant t;
  if (auth != metadata.end() &&
      tenants_->AuthenticateHeader({auth->second.data(), auth->second.size()}, &t))
    return grpc::Status::OK;
  return {grpc::StatusCode::UNAUTHENTICATED, TenantRegistry::kNeedsToken};
}

}  // namespace hairsim
