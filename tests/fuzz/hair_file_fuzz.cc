// libFuzzer: the hair-file readers (ReadHairFile) on any bytes. One target
// for the three formats: the first byte picks the format (its value mod 3:
// 0 .hair, 1 .data, 2 PLY), the rest is the file, so that the corpus and
// the fuzzer's mutations share one binary. Any bytes give a status, never a
// crash, a hang or an allocation the bytes do not hold (ASan's allocation
// limit catches those); and strands that read write back in the same
// format and read back as the same strands, every bit.
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "hairsim/sim/hair_file.h"

namespace {

bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), 4 * a.size()) == 0);
}

bool SameStrands(const hairsim::StrandSet& a, const hairsim::StrandSet& b) {
  return a.points_per_strand == b.points_per_strand && SameBits(a.position, b.position) &&
         SameBits(a.thickness, b.thickness) && SameBits(a.color, b.color);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  constexpr hairsim::HairFileFormat kFormats[] = {hairsim::HairFileFormat::kCyHair,
                                                  hairsim::HairFileFormat::kUscData,
                                                  hairsim::HairFileFormat::kPly};
  const hairsim::HairFileFormat format = kFormats[data[0] % 3];
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  hairsim::StrandSet strands;
  if (!hairsim::ReadHairFile(format, bytes, &strands).ok()) {
    // A refused file leaves nothing behind.
    if (!strands.points_per_strand.empty() || !strands.position.empty() || strands.dropped != 0)
      std::abort();
    return 0;
  }
  // What was read holds its invariants, and writes and reads back the same.
  const size_t points = strands.PointCount();
  if (strands.position.size() != 3 * points ||
      (!strands.thickness.empty() && strands.thickness.size() != points) ||
      (!strands.color.empty() && strands.color.size() != 3 * points))
    std::abort();
  std::string written;
  if (!hairsim::WriteHairFile(format, strands, &written).ok()) std::abort();
  hairsim::StrandSet again;
  if (!hairsim::ReadHairFile(format, written, &again).ok() || again.dropped != 0 ||
      !SameStrands(strands, again))
    std::abort();
  return 0;
}
