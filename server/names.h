// Names clients give: the one form of a chosen session id or a tenant's
// name, and client text quoted in an error message (at most `max`
// characters, the rest elided, so a megabyte name is not sent back a
// megabyte long).
#pragma once

#include <sys/random.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <string>

#include "hairsim/sim/status.h"

namespace hairsim {

// Names the API takes (presets, sections, views) are short; longer is
// refused without being quoted whole.
inline constexpr size_t kMaxNameChars = 64;

// [a-z0-9-]{1,40}: a chosen session id, a tenant's name.
inline bool IsShortName(const std::string& s) {
  if (s.empty() || s.size() > 40) return false;
  for (char c : s)
    if (!(std::islower(static_cast<unsigned char>(c)) ||
          std::isdigit(static_cast<unsigned char>(c)) || c == '-'))
      return false;
  return true;
}

inline std::string Echo(const std::string& s, size_t max = 64) {
  std::string out(1, '\'');
  out.append(s, 0, std::min(s.size(), max));
  if (s.size() <= max) return out.append(1, '\'');
  return out.append("...' (").append(std::to_string(s.size())).append(" characters)");
}

// 128 bits from the OS as 32 hex digits: ids (sessions, jobs) no one can
// guess from others. False when the OS has none to give.
inline bool RandomSuffix(std::string* out) {
  unsigned char bytes[16];
  size_t got = 0;
  while (got < sizeof bytes) {
    const ssize_t n = getrandom(bytes + got, sizeof bytes - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    got += static_cast<size_t>(n);
  }
  char hex[33];
  for (int i = 0; i < 16; ++i) std::snprintf(hex + 2 * i, 3, "%02x", bytes[i]);
  *out = std::string(hex, 32);
  return true;
}

// A new resource id of `kind` ("session", "job") on `pod`: from a client's
// chosen `client_id` ([a-z0-9-]{1,40}; a tenant's chosen ids are its own,
// so two tenants may both choose "salon-42" and neither learns of the
// other's), else 128 random bits. `taken(id)` says whether an id is in use.
template <typename Taken>
Status NewResourceId(const std::string& pod, const std::string& kind, const std::string& client_id,
                     const std::string& tenant, Taken taken, std::string* id) {
  if (!client_id.empty()) {
    if (!IsShortName(client_id)) return InvalidArgument(kind + "_id: must match [a-z0-9-]{1,40}");
    *id = pod + "." + (tenant.empty() ? "" : tenant + ".") + client_id;
    if (taken(*id))
      return {StatusCode::kAlreadyExists, kind + "_id: " + kind + "s/" + *id + " exists"};
    return Status::Ok();
  }
  do {
    std::string suffix;
    if (!RandomSuffix(&suffix))
      return {StatusCode::kUnavailable, kind + "s: the system's random numbers are unavailable"};
    *id = pod + "." + suffix;
  } while (taken(*id));
  return Status::Ok();
}

}  // namespace hairsim
