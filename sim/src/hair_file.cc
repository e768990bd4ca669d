// Hair files: a reader and a writer per format, over bytes in memory.
//
// Reading goes bytes -> RawStrands (every strand the file holds, as it
// holds it) -> StrandSet (the strands kept: at least 3 points, all finite).
// Every count a file declares is checked against the limits and against
// the bytes left before anything is sized by it, so an allocation never
// exceeds what the bytes can hold. Values are copied out with memcpy: the
// arrays of a file need not be aligned.
#include "hairsim/sim/hair_file.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <limits>
#include <utility>

#include "byte_cursor.h"
#include "raw_strands.h"

namespace hairsim {
namespace {

// The formats are little-endian and the readers copy their arrays straight
// into floats and ints.
static_assert(std::endian::native == std::endian::little, "hair files need a little-endian host");
static_assert(std::numeric_limits<float>::is_iec559 && sizeof(float) == 4);

Status Bad(const std::string& why) {
  return HairFileError(why);
}
std::string Str(uint64_t v) {
  return std::to_string(v);
}

bool AllFinite(const float* v, size_t n) {
  return std::all_of(v, v + n, [](float x) { return std::isfinite(x); });
}

// Moves `n` points' worth (`per_point` values each) from point `from` back to
// point `to` <= `from`; nothing for an absent (empty) array.
void MovePointsBack(std::vector<float>* v, size_t per_point, size_t from, size_t to, size_t n) {
  if (v->empty() || from == to) return;
  const auto first = v->begin() + static_cast<std::ptrdiff_t>(from * per_point);
  std::copy(first, first + static_cast<std::ptrdiff_t>(n * per_point),
            v->begin() + static_cast<std::ptrdiff_t>(to * per_point));
}

// The strands of `raw` with at least 2 points, all finite, compacted in
// place and moved into `out`; the others are counted in out->dropped.
void KeepGoodStrands(RawStrands* raw, StrandSet* out) {
  *out = StrandSet{};
  size_t read = 0;   // first point of the strand at hand in `raw`
  size_t write = 0;  // points kept so far
  for (const uint64_t n : raw->points) {
    const bool keep = n >= 2 && AllFinite(raw->position.data() + 3 * read, 3 * n);
    if (keep) {
      MovePointsBack(&raw->position, 3, read, write, n);
      MovePointsBack(&raw->thickness, 1, read, write, n);
      MovePointsBack(&raw->color, 3, read, write, n);
      out->points_per_strand.push_back(static_cast<int>(n));
      write += n;
    } else {
      ++out->dropped;
    }
    read += n;
  }
  raw->position.resize(3 * write);
  if (!raw->thickness.empty()) raw->thickness.resize(write);
  if (!raw->color.empty()) raw->color.resize(3 * write);
  out->position = std::move(raw->position);
  out->thickness = std::move(raw->thickness);
  out->color = std::move(raw->color);
  out->default_thickness = raw->default_thickness;
}

// The points of `s`, once its arrays are found to agree: every strand has
// at least 2 points, position 3 per point, thickness and colour absent or
// 1 and 3 per point, and the counts within what a hair file may hold.
Status CheckStrandSet(const StrandSet& s, uint64_t* points) {
  if (s.points_per_strand.size() > kMaxHairFileStrands)
    return Bad("the set has " + Str(s.points_per_strand.size()) + " strands, more than " +
               Str(kMaxHairFileStrands));
  uint64_t total = 0;
  for (size_t i = 0; i < s.points_per_strand.size(); ++i) {
    const int n = s.points_per_strand[i];
    if (n < 2)
      return Bad("strand " + Str(i) + " has " + std::to_string(n) +
                 " points, a strand needs at least 2");
    total += static_cast<uint64_t>(n);
  }
  if (total > kMaxHairFilePoints)
    return Bad("the set has " + Str(total) + " points, more than " + Str(kMaxHairFilePoints));
  if (s.position.size() != 3 * total)
    return Bad(Str(s.position.size()) + " position values for " + Str(total) +
               " points (needs 3 per point)");
  if (!s.thickness.empty() && s.thickness.size() != total)
    return Bad(Str(s.thickness.size()) + " thickness values for " + Str(total) + " points");
  if (!s.color.empty() && s.color.size() != 3 * total)
    return Bad(Str(s.color.size()) + " colour values for " + Str(total) +
               " points (needs 3 per point)");
  *points = total;
  return Status::Ok();
}

template <typename T>
void Put(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}
void PutFloats(std::string* out, const std::vector<float>& v) {
  out->append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
}

// ---- Cem Yuksel's .hair ----------------------------------------------------

constexpr size_t kCyHeaderBytes = 128;
constexpr size_t kCyInfoBytes = 88;
constexpr char kCyMagic[4] = {'H', 'A', 'I', 'R'};
constexpr uint32_t kCySegments = 1, kCyPoints = 2, kCyThickness = 4, kCyTransparency = 8,
                   kCyColor = 16;
// A segment count is a uint16: a strand has at most 65535 + 1 points.
constexpr uint64_t kCyMaxStrandPoints = 65536;

// The header's counts; its defaults (thickness, transparency, colour) only
// stand for arrays the file leaves out, and a StrandSet leaves them out too.
struct CyHeader {
  uint32_t strands = 0;
  uint32_t points = 0;
  uint32_t flags = 0;
  uint32_t default_segments = 0;   // segments of every strand without a segments array
  float default_thickness = 0.0f;  // of every point without a thickness array, file units
};

Status ReadCyHeader(Cursor* c, CyHeader* h) {
  if (c->left() < kCyHeaderBytes)
    return Bad("truncated: the .hair header needs 128 bytes, " + Str(c->left()) + " given");
  char magic[4];
  c->GetArray(4, magic);
  if (std::memcmp(magic, kCyMagic, 4) != 0) return Bad("not a .hair file (no HAIR magic)");
  c->Get(&h->strands), c->Get(&h->points), c->Get(&h->flags), c->Get(&h->default_segments);
  c->Get(&h->default_thickness);
  c->Skip(kCyHeaderBytes - 24);  // default transparency, colour; info
  if (h->strands > kMaxHairFileStrands)
    return Bad("declares " + Str(h->strands) + " strands, more than " + Str(kMaxHairFileStrands));
  if (h->points > kMaxHairFilePoints)
    return Bad("declares " + Str(h->points) + " points, more than " + Str(kMaxHairFilePoints));
  if (!(h->flags & kCyPoints)) return Bad(".hair file without a points array (flag 2 unset)");
  return Status::Ok();
}

// Points of each strand: from the segments array, or the header's default.
Status ReadCyStrandPoints(Cursor* c, const CyHeader& h, std::vector<uint64_t>* points) {
  if (h.flags & kCySegments) {
    std::vector<uint16_t> segments;
    if (h.strands > c->left() / 2)
      return Bad("truncated: the segments array of " + Str(h.strands) + " strands needs " +
                 Str(2 * uint64_t{h.strands}) + " bytes, " + Str(c->left()) + " left");
    segments.resize(h.strands);
    c->GetArray(h.strands, segments.data());
    points->assign(segments.begin(), segments.end());
    for (uint64_t& n : *points) ++n;
  } else {
    points->assign(h.strands, uint64_t{h.default_segments} + 1);
  }
  uint64_t sum = 0;
  for (const uint64_t n : *points) sum += n;  // <= 4e6 * 2^32: no overflow
  if (sum != h.points)
    return Bad("the header declares " + Str(h.points) + " points, its strands hold " + Str(sum));
  return Status::Ok();
}

// A per-point array of `values` floats, into `out`, or skipped when `out`
// is null.
Status ReadCyArray(Cursor* c, const char* what, uint64_t values, std::vector<float>* out) {
  if (values > c->left() / sizeof(float))
    return Bad("truncated: the " + std::string(what) + " array needs " + Str(4 * values) +
               " bytes, " + Str(c->left()) + " left");
  if (!out) {
    c->Skip(4 * values);
    return Status::Ok();
  }
  out->resize(values);
  c->GetArray(values, out->data());
  return Status::Ok();
}

Status ReadCyHair(std::string_view bytes, RawStrands* raw) {
  Cursor c(bytes);
  CyHeader h;
  if (Status s = ReadCyHeader(&c, &h); !s.ok()) return s;
  if (Status s = ReadCyStrandPoints(&c, h, &raw->points); !s.ok()) return s;
  const uint64_t p = h.points;
  if (Status s = ReadCyArray(&c, "points", 3 * p, &raw->position); !s.ok()) return s;
  if (h.flags & kCyThickness) {
    if (Status s = ReadCyArray(&c, "thickness", p, &raw->thickness); !s.ok()) return s;
  } else if (std::isfinite(h.default_thickness) && h.default_thickness > 0.0f) {
    raw->default_thickness = h.default_thickness;
  }
  if (h.flags & kCyTransparency)
    if (Status s = ReadCyArray(&c, "transparency", p, nullptr); !s.ok()) return s;
  if (h.flags & kCyColor)
    if (Status s = ReadCyArray(&c, "colour", 3 * p, &raw->color); !s.ok()) return s;
  if (c.left() != 0) return Bad(TrailingBytes(c.left(), "the last array of the .hair file"));
  return Status::Ok();
}

// Whether the strands need a segments array: they do unless all are as long
// as the first, and one is longer than a uint16 segment count allows (the
// header's uint32 default count then stands for them all). False, with an
// error in `status`, when they need one and cannot have it.
bool NeedsCySegments(const std::vector<int>& points, Status* status) {
  const bool uniform =
      std::all_of(points.begin(), points.end(), [&](int n) { return n == points.front(); });
  for (size_t i = 0; i < points.size(); ++i) {
    if (static_cast<uint64_t>(points[i]) <= kCyMaxStrandPoints) continue;
    if (!uniform)
      *status = Bad("strand " + Str(i) + " has " + std::to_string(points[i]) +
                    " points: a .hair strand has at most 65536 (a uint16 segment count) unless "
                    "all strands are as long");
    return false;
  }
  return true;
}

Status WriteCyHair(const StrandSet& s, std::string* out) {
  uint64_t points = 0;
  if (Status st = CheckStrandSet(s, &points); !st.ok()) return st;
  Status st;
  const bool segments = NeedsCySegments(s.points_per_strand, &st);
  if (!st.ok()) return st;
  // Header: counts, which arrays follow, the defaults cyHairFile uses, info.
  uint32_t flags = kCyPoints;
  if (segments) flags |= kCySegments;
  if (!s.thickness.empty()) flags |= kCyThickness;
  if (!s.color.empty()) flags |= kCyColor;
  out->append(kCyMagic, 4);
  Put(out, static_cast<uint32_t>(s.points_per_strand.size()));
  Put(out, static_cast<uint32_t>(points));
  Put(out, flags);
  Put(out, static_cast<uint32_t>(segments ? 0 : s.points_per_strand.front() - 1));
  for (const float v : {1.0f, 0.0f, 1.0f, 1.0f, 1.0f}) Put(out, v);  // thickness, transp., rgb
  std::string info(kCyInfoBytes, '\0');
  info.replace(0, 7, "hairsim");
  *out += info;
  // The arrays, in the order of their flags.
  if (segments)
    for (const int n : s.points_per_strand) Put(out, static_cast<uint16_t>(n - 1));
  PutFloats(out, s.position);
  PutFloats(out, s.thickness);
  PutFloats(out, s.color);
  return Status::Ok();
}

// ---- USC-HairSalon .data ---------------------------------------------------

// The points of every strand of a .data file, checking the layout without
// copying any point (so that the copy can be sized exactly).
Status ScanUscData(std::string_view bytes, std::vector<uint64_t>* points) {
  Cursor c(bytes);
  int32_t strands = 0;
  if (!c.Get(&strands))
    return Bad("truncated: a .data file starts with a 4-byte strand count, " + Str(c.left()) +
               " bytes given");
  if (strands < 0) return Bad("negative strand count " + std::to_string(strands));
  const auto count = static_cast<uint64_t>(strands);
  if (count > kMaxHairFileStrands)
    return Bad("declares " + Str(count) + " strands, more than " + Str(kMaxHairFileStrands));
  if (count > c.left() / 4)
    return Bad("truncated: " + Str(count) + " strands need at least " + Str(4 * count) +
               " bytes, " + Str(c.left()) + " left");
  points->reserve(count);
  uint64_t total = 0;
  for (uint64_t i = 0; i < count; ++i) {
    auto where = [&] { return "strand " + Str(i) + " of " + Str(count); };
    int32_t n = 0;
    if (!c.Get(&n))
      return Bad("truncated: " + where() + " needs 4 bytes for its point count, " + Str(c.left()) +
                 " left");
    if (n < 0) return Bad(where() + ": negative point count " + std::to_string(n));
    total += static_cast<uint64_t>(n);
    if (total > kMaxHairFilePoints)
      return Bad(where() + " brings the points to " + Str(total) + ", more than " +
                 Str(kMaxHairFilePoints));
    if (!c.Skip(12 * static_cast<uint64_t>(n)))
      return Bad("truncated: " + where() + " needs " + Str(12 * static_cast<uint64_t>(n)) +
                 " bytes, " + Str(c.left()) + " left");
    points->push_back(static_cast<uint64_t>(n));
  }
  if (c.left() != 0) return Bad(TrailingBytes(c.left(), "the last strand of the .data file"));
  return Status::Ok();
}

Status ReadUscData(std::string_view bytes, RawStrands* raw) {
  if (Status s = ScanUscData(bytes, &raw->points); !s.ok()) return s;
  uint64_t total = 0;
  for (const uint64_t n : raw->points) total += n;
  raw->position.resize(3 * total);
  // The scan checked the layout: copy each strand's points after its count.
  Cursor c(bytes);
  c.Skip(4);
  float* to = raw->position.data();
  for (const uint64_t n : raw->points) {
    c.Skip(4);
    c.GetArray(3 * n, to);
    to += 3 * n;
  }
  return Status::Ok();
}

Status WriteUscData(const StrandSet& s, std::string* out) {
  uint64_t points = 0;
  if (Status st = CheckStrandSet(s, &points); !st.ok()) return st;
  // Positions only: a .data file has no thickness or colour.
  out->reserve(4 + 4 * s.points_per_strand.size() + 12 * points);
  Put(out, static_cast<int32_t>(s.points_per_strand.size()));
  const char* from = reinterpret_cast<const char*>(s.position.data());
  for (const int n : s.points_per_strand) {
    Put(out, static_cast<int32_t>(n));
    out->append(from, 12 * static_cast<size_t>(n));
    from += 12 * static_cast<size_t>(n);
  }
  return Status::Ok();
}

// ---- PLY strands (ply_strands.cc reads them) -------------------------------

Status WritePly(const StrandSet& s, std::string* out) {
  uint64_t points = 0;
  if (Status st = CheckStrandSet(s, &points); !st.ok()) return st;
  // Float thickness and colour (fractions) when the strands have them, so
  // that the reader gives back the same bits.
  const bool thick = !s.thickness.empty(), color = !s.color.empty();
  *out += "ply\nformat binary_little_endian 1.0\ncomment hairsim\n";
  *out += "element vertex " + Str(points) + "\nproperty float x\nproperty float y\n";
  *out += "property float z\n";
  if (thick) *out += "property float thickness\n";
  if (color) *out += "property float red\nproperty float green\nproperty float blue\n";
  *out += "element strand " + Str(s.points_per_strand.size()) + "\n";
  *out += "property int segment_count\nend_header\n";
  for (uint64_t v = 0; v < points; ++v) {
    for (int k = 0; k < 3; ++k) Put(out, s.position[3 * v + k]);
    if (thick) Put(out, s.thickness[v]);
    if (color)
      for (int k = 0; k < 3; ++k) Put(out, s.color[3 * v + k]);
  }
  for (const int n : s.points_per_strand) Put(out, static_cast<int32_t>(n - 1));
  return Status::Ok();
}

Status ReadRaw(HairFileFormat format, std::string_view bytes, RawStrands* raw) {
  switch (format) {
    case HairFileFormat::kCyHair:
      return ReadCyHair(bytes, raw);
    case HairFileFormat::kUscData:
      return ReadUscData(bytes, raw);
    case HairFileFormat::kPly:
      return ReadPlyStrands(bytes, raw);
  }
  return Bad("unknown format");
}

}  // namespace

const char* HairFileFormatName(HairFileFormat format) {
  switch (format) {
    case HairFileFormat::kCyHair:
      return "hair";
    case HairFileFormat::kUscData:
      return "data";
    case HairFileFormat::kPly:
      return "ply";
  }
  return "?";
}

bool ParseHairFileFormat(const std::string& name, HairFileFormat* out) {
  for (const HairFileFormat f :
       {HairFileFormat::kCyHair, HairFileFormat::kUscData, HairFileFormat::kPly}) {
    if (name == HairFileFormatName(f)) {
      *out = f;
      return true;
    }
  }
  return false;
}

Status ReadHairFile(HairFileFormat format, std::string_view bytes, StrandSet* out) {
  *out = StrandSet{};
  RawStrands raw;
  if (Status s = ReadRaw(format, bytes, &raw); !s.ok()) return s;
  KeepGoodStrands(&raw, out);
  return Status::Ok();
}

Status WriteHairFile(HairFileFormat format, const StrandSet& strands, std::string* out) {
  out->clear();
  std::string bytes;
  Status s = Bad("unknown format");
  switch (format) {
    case HairFileFormat::kCyHair:
      s = WriteCyHair(strands, &bytes);
      break;
    case HairFileFormat::kUscData:
      s = WriteUscData(strands, &bytes);
      break;
    case HairFileFormat::kPly:
      s = WritePly(strands, &bytes);
      break;
  }
  if (s.ok()) *out = std::move(bytes);
  return s;
}

}  // namespace hairsim
