// Tenants of one server, from the file hairsimd --auth-tokens names: one
// line a tenant, "SHA256-OF-TOKEN NAME QUOTA" (64 hex digits; a name of
// [a-z0-9-]{1,40}; the most sessions it may hold), '#' comments and blank
// lines ignored. A call carries "authorization: Bearer TOKEN"; the token's
// SHA-256 is compared with every tenant's in constant time, so neither a
// token nor how much of one matched shows in the time a call takes, and
// the file holds no token. Reload swaps the table whole (SIGHUP), adding
// or revoking tenants without a restart; a file that fails to load leaves
// the old table in force.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <vector>

#include "hairsim/sim/status.h"

namespace hairsim {

struct Tenant {
  std::string name;
  int quota = 0;  // sessions it may hold at once
};

class TenantRegistry {
 public:
  using Digest = std::array<uint8_t, 32>;

  // Reads `path`; on failure (a message naming the line) the table in force stays.
  Status Load(const std::string& path);
  // The tenant whose token this is; false for none.
  bool Authenticate(const std::string& token, Tenant* out) const;
  // The tenant of an "authorization" header's value, "Bearer TOKEN";
  // false for another form or an unknown token.
  bool AuthenticateHeader(std::string_view authorization, Tenant* out) const;
  // What a call without a valid token is told (UNAUTHENTICATED).
  static constexpr const char* kNeedsToken =
      "authorization: this server needs a tenant's token (authorization: Bearer TOKEN)";
  int size() const;

  static Digest Sha256(const std::string& bytes);
  // The tenants of a file's text, or the first bad line.
  static Status Parse(const std::string& text, std::vector<std::pair<Digest, Tenant>>* out);

 private:
  mutable std::mutex mu_;
  std::shared_ptr<const std::vector<std::pair<Digest, Tenant>>> table_ =
      std::make_shared<std::vector<std::pair<Digest, Tenant>>>();
};

}  // namespace hairsim
