// The tenants' tokens checked on a call's headers, before gRPC reads its
// message: a caller without a valid token costs the server its headers,
// never the decoding of what it sent (a message of 200 MB of empty
// repeated entries decodes to gigabytes). The handlers authenticate again
// (HairSimulationService::Authenticate) to learn the tenant.
#pragma once

#include <grpcpp/security/auth_metadata_processor.h>

namespace hairsim {

class TenantRegistry;

class TokenGate : public grpc::AuthMetadataProcessor {
 public:
  explicit TokenGate(const TenantRegistry* tenants) : tenants_(tenants) {}
  // A table lookup under a lock: run on gRPC's own thread.
  bool IsBlocking() const override { return false; }
  // OK for a valid "authorization: Bearer TOKEN" and for the health and
  // reflection services (probes carry no token); UNAUTHENTICATED otherwise.
  grpc::Status Process(const InputMetadata& metadata, grpc::AuthContext* context,
                       OutputMetadata* consumed, OutputMetadata* response) override;

 private:
  const TenantRegistry* tenants_;
};

}  // namespace hairsim
