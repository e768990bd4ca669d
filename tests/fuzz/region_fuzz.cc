// libFuzzer: hairctl's --region spec (ParseRegionSpec) on any text: a
// Region or an error naming the part, never a crash (nor, under UBSan, a
// number that does not fit its field).
#include <cstdint>
#include <string>

#include "region_spec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  hairsim::v1::Region r;
  std::string error;
  (void)hairsim::ParseRegionSpec(std::string(reinterpret_cast<const char*>(data), size), &r,
                                 &error);
  return 0;
}
