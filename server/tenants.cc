#include "tenants.h"

#include <openssl/crypto.h>
#include <openssl/sha.h>

#include <cctype>
#include <fstream>
#include <set>
#include <sstream>

#include "names.h"

namespace hairsim {
namespace {

bool HexDigest(const std::string& hex, TenantRegistry::Digest* out) {
  if (hex.size() != 64) return false;
  for (size_t i = 0; i < 32; ++i) {
    unsigned v = 0;
    for (int k = 0; k < 2; ++k) {
      const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(hex[2 * i + k])));
      if (!std::isxdigit(static_cast<unsigned char>(c))) return false;
      v = v * 16 + static_cast<unsigned>(c <= '9' ? c - '0' : c - 'a' + 10);
    }
    (*out)[i] = static_cast<uint8_t>(v);
  }
  return true;
}

}  // namespace

TenantRegistry::Digest TenantRegistry::Sha256(const std::string& bytes) {
  Digest d;
  SHA256(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), d.data());
  return d;
}

Status TenantRegistry::Parse(const std::string& text, std::vector<std::pair<Digest, Tenant>>* out) {
  std::istringstream in(text);
  std::string line;
  std::set<std::string> names;
  out->clear();
  for (int n = 1; std::getline(in, line); ++n) {
    const std::string at = "auth-tokens line " + std::to_string(n) + ": ";
    const size_t hash = line.find('#');
    std::istringstream fields(line.substr(0, hash));
    std::string hex, name, quota, extra;
    if (!(fields >> hex)) continue;  // blank or a comment
    if (!(fields >> name >> quota) || (fields >> extra))
      return InvalidArgument(at + "want SHA256-OF-TOKEN NAME QUOTA");
    Digest d;
    if (!HexDigest(hex, &d))
      return InvalidArgument(at + "the token's SHA-256 must be 64 hex digits");
    if (!IsShortName(name)) return InvalidArgument(at + "the name must match [a-z0-9-]{1,40}");
    if (!names.insert(name).second) return InvalidArgument(at + "tenant " + name + " twice");
    char* end = nullptr;
    const long q = std::strtol(quota.c_str(), &end, 10);
    if (*end != '\0' || q < 0 || q > 1'000'000)
      return InvalidArgument(at + "the quota must be a whole number in [0, 1000000]");
    out->push_back({d, Tenant{name, static_cast<int>(q)}});
  }
  return Status::Ok();
}

Status TenantRegistry::Load(const std::string& path) {
  std::ifstream f(path);
  if (!f) return InvalidArgument("--auth-tokens: cannot read " + path);
  std::stringstream ss;
  ss << f.rdbuf();
  auto table = std::make_shared<std::vector<std::pair<Digest, Tenant>>>();
  if (Status s = Parse(ss.str(), table.get()); !s.ok()) return s;
  std::lock_guard<std::mutex> lock(mu_);
  table_ = std::move(table);
  return Status::Ok();
}

bool TenantRegistry::AuthenticateHeader(std::string_view authorization, Tenant* out) const {
  constexpr std::string_view kBearer = "Bearer ";
  return authorization.substr(0, kBearer.size()) == kBearer &&
         Authenticate(std::string(authorization.substr(kBearer.size())), out);
}

bool TenantRegistry::Authenticate(const std::string& token, Tenant* out) const {
  std::shared_ptr<const std::vector<std::pair<Digest, Tenant>>> table;
  {
    std::lock_guard<std::mutex> lock(mu_);
    table = table_;
  }
  const Digest d = Sha256(token);
  const Tenant* found = nullptr;
  // Every entry compared, each in constant time.
  for (const auto& [digest, tenant] : *table)
    if (CRYPTO_memcmp(digest.data(), d.data(), d.size()) == 0) found = &tenant;
  if (found == nullptr) return false;
  *out = *found;
  return true;
}

int TenantRegistry::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return static_cast<int>(table_->size());
}

}  // namespace hairsim
