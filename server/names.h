// Names clients give: the one form of a chosen session id or a tenant's
// name, and client text quoted in an error message (at most `max`
// characters, the rest elided, so a megabyte name is not sent back a
// megabyte long).
#pragma once

#include <algorithm>
#include <cctype>
#include <string>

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

}  // namespace hairsim
