// Transport security of hairsimd: TLS from PEM files (a certificate chain
// and its key; a client CA to require client certificates), and the rule
// that plaintext is for loopback development only.
#pragma once

#include <grpcpp/security/server_credentials.h>

#include <memory>
#include <string>

#include "hairsim/sim/status.h"

namespace hairsim {

struct TlsFiles {
  std::string cert, key;  // PEM; both or neither
  std::string client_ca;  // PEM; set: every client must present a certificate it signed
};

// The server credentials for `listen`: TLS from the files, or plaintext
// when none are given and `listen` is a loopback address (127.0.0.0/8,
// [::1], localhost). With `gate`, every call's headers pass it before its
// message is read (plaintext then takes gRPC's local credentials, which
// hold a gate and check the peer is on loopback). Names the flag or file
// at fault.
Status ServerCredentialsFor(const std::string& listen, const TlsFiles& files,
                            std::shared_ptr<grpc::AuthMetadataProcessor> gate,
                            std::shared_ptr<grpc::ServerCredentials>* out);

// Whether `listen` (HOST:PORT) is on the loopback interface only.
bool IsLoopback(const std::string& listen);

}  // namespace hairsim
