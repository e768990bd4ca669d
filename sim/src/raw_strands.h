// What the hair file readers share (hair_file.cc, ply_strands.cc): every
// strand as a file holds it, before the drop rule, and the error forms.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hairsim/sim/status.h"

namespace hairsim {

// Every strand of a file before the drop rule. Invariant: `points` sums to
// position.size() / 3; thickness is empty or 1 per point, color empty or 3.
struct RawStrands {
  std::vector<uint64_t> points;    // points of each strand
  std::vector<float> position;     // 3 per point, strand after strand
  std::vector<float> thickness;    // per point, in the file's units, or empty
  std::vector<float> color;        // 3 per point, [0, 1] by convention, or empty
  float default_thickness = 0.0f;  // the file's thickness for every point, file units; 0: none
};

inline Status HairFileError(const std::string& why) {
  return InvalidArgument("hair file: " + why);
}
inline std::string TrailingBytes(size_t n, const char* after) {
  return std::to_string(n) + " bytes after " + after + " (the file is longer than it declares)";
}

// PLY strands (ascii or binary little-endian) into `raw`: see ReadHairFile.
Status ReadPlyStrands(std::string_view bytes, RawStrands* raw);

}  // namespace hairsim
