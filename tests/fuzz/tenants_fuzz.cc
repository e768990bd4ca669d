// libFuzzer: the tenants file (TenantRegistry::Parse) on any text: tenants
// or the first bad line, never a crash.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "tenants.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::vector<std::pair<hairsim::TenantRegistry::Digest, hairsim::Tenant>> out;
  (void)hairsim::TenantRegistry::Parse(std::string(reinterpret_cast<const char*>(data), size),
                                       &out);
  return 0;
}
