// Hair files as hair tools exchange them: Cem Yuksel's .hair, USC-HairSalon
// .data and PLY strands, read from and written to bytes (no file system).
// A StrandSet holds the strands as the file has them: in the file's own
// units and axes, every strand at least one segment long and finite
// (the others are dropped on reading, and counted).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "hairsim/sim/status.h"

namespace hairsim {

enum class HairFileFormat {
  kCyHair,  // ".hair": the HAIR header, then segment, point, thickness, transparency, colour arrays
  kUscData,  // ".data": int32 strand count, then per strand int32 point count and float xyz
  kPly,      // PLY strands: vertex x, y, z plus a per-strand count or a per-vertex strand index
};
const char* HairFileFormatName(HairFileFormat format);  // "hair", "data", "ply"
// False for a name that is none of them.
bool ParseHairFileFormat(const std::string& name, HairFileFormat* out);

// Strands as a file holds them. Only positions decide which strands are
// dropped; thickness and colour are the file's values, unchecked.
struct StrandSet {
  std::vector<int> points_per_strand;  // >= 2 each
  std::vector<float> position;         // 3 per point, strand after strand
  std::vector<float> thickness;        // per point, in the file's units, or empty
  std::vector<float> color;            // 3 per point (RGB, [0, 1] by convention), or empty
  // Where `thickness` is empty: the file's one thickness for every point
  // (a .hair header's default), file units; 0 when it gives none.
  float default_thickness = 0.0f;
  int dropped = 0;  // strands left out on reading: fewer than 2 points, or not finite
  size_t PointCount() const { return position.size() / 3; }
  int StrandCount() const { return static_cast<int>(points_per_strand.size()); }
};

// Largest counts a file may declare: a file that declares more is refused
// before anything is allocated (and no array is allocated beyond what the
// bytes can hold).
inline constexpr size_t kMaxHairFileStrands = 4'000'000;
inline constexpr size_t kMaxHairFilePoints = 64'000'000;

// InvalidArgument naming what is wrong ("hair file: truncated: ...",
// "hair file: strand 12: ..."), and `out` left empty, for a file that is
// truncated, inconsistent, not the format, or over the limits.
Status ReadHairFile(HairFileFormat format, std::string_view bytes, StrandSet* out);

// The strands in `format` (binary little-endian PLY), replacing `out`.
// .hair and PLY keep thickness and colour when the set has them (PLY as
// float properties thickness, red, green, blue); .data holds positions only. InvalidArgument ("hair
// file: ...", `out` left empty) for a set whose arrays disagree in size, a strand of fewer than 2
// points, counts over the limits above, or a strand the format cannot hold
// (.hair: more than 65536 points, its segment count being a uint16).
Status WriteHairFile(HairFileFormat format, const StrandSet& strands, std::string* out);

}  // namespace hairsim
