#include "tls.h"

#include <arpa/inet.h>
#include <grpcpp/security/server_credentials.h>

#include <fstream>
#include <sstream>

namespace hairsim {
namespace {

Status ReadPem(const std::string& flag, const std::string& path, std::string* out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return InvalidArgument(flag + ": cannot read " + path);
  std::stringstream ss;
  ss << f.rdbuf();
  *out = ss.str();
  if (out->find("-----BEGIN ") == std::string::npos)
    return InvalidArgument(flag + ": " + path + " is not PEM");
  return Status::Ok();
}

}  // namespace

bool IsLoopback(const std::string& listen) {
  const size_t colon = listen.rfind(':');
  const std::string host = listen.substr(0, colon == std::string::npos ? listen.size() : colon);
  // An address of 127.0.0.0/8 (not a name that merely starts "127.").
  in_addr v4{};
  if (::inet_pton(AF_INET, host.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127;
  return host == "[::1]" || host == "localhost";
}

Status ServerCredentialsFor(const std::string& listen, const TlsFiles& files,
                            std::shared_ptr<grpc::AuthMetadataProcessor> gate,
                            std::shared_ptr<grpc::ServerCredentials>* out) {
  if (files.cert.empty() != files.key.empty())
    return InvalidArgument("--tls-cert and --tls-key go together");
  if (files.cert.empty()) {
    if (!files.client_ca.empty()) return InvalidArgument("--tls-client-ca needs --tls-cert");
    if (!IsLoopback(listen))
      return InvalidArgument("--listen " + listen +
                             ": plaintext only on loopback; give --tls-cert and --tls-key");
    *out = gate ? grpc::experimental::LocalServerCredentials(LOCAL_TCP)
                : grpc::InsecureServerCredentials();
    if (gate) (*out)->SetAuthMetadataProcessor(gate);
    return Status::Ok();
  }
  grpc::SslServerCredentialsOptions o(GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE);
  grpc::SslServerCredentialsOptions::PemKeyCertPair pair;
  if (Status s = ReadPem("--tls-cert", files.cert, &pair.cert_chain); !s.ok()) return s;
  if (Status s = ReadPem("--tls-key", files.key, &pair.private_key); !s.ok()) return s;
  o.pem_key_cert_pairs.push_back(pair);
  if (!files.client_ca.empty()) {
    if (Status s = ReadPem("--tls-client-ca", files.client_ca, &o.pem_root_certs); !s.ok())
      return s;
    o.client_certificate_request = GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  *out = grpc::SslServerCredentials(o);
  if (gate) (*out)->SetAuthMetadataProcessor(gate);
  return Status::Ok();
}

}  // namespace hairsim
