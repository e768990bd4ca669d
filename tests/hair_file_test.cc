#include "hairsim/sim/hair_file.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "largest_allocation.h"

using hairsim::test::largest_allocation;

namespace hairsim {
namespace {

constexpr HairFileFormat kFormats[] = {HairFileFormat::kCyHair, HairFileFormat::kUscData,
                                       HairFileFormat::kPly};

// A set of `strands` strands of 3..40 points, varied positions (among them
// -0, a subnormal and the largest float, to hold the copy to every bit),
// with per-point thickness and colour when asked.
StrandSet MakeStrands(int strands, bool thickness, bool color, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> points(3, 40);
  std::uniform_real_distribution<float> coord(-0.3f, 0.3f), unit(0.0f, 1.0f);
  StrandSet s;
  for (int i = 0; i < strands; ++i) {
    const int n = points(rng);
    s.points_per_strand.push_back(n);
    for (int k = 0; k < 3 * n; ++k) s.position.push_back(coord(rng) * static_cast<float>(i + 1));
    for (int k = 0; thickness && k < n; ++k) s.thickness.push_back(unit(rng) * 1e-4f);
    for (int k = 0; color && k < 3 * n; ++k) s.color.push_back(unit(rng));
  }
  s.position[0] = -0.0f;
  s.position[1] = std::numeric_limits<float>::denorm_min();
  s.position[2] = std::numeric_limits<float>::max();
  return s;
}

bool SameBits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), 4 * a.size()) == 0);
}

void ExpectSameStrands(const StrandSet& want, const StrandSet& got) {
  EXPECT_EQ(got.points_per_strand, want.points_per_strand);
  EXPECT_TRUE(SameBits(got.position, want.position));
  EXPECT_TRUE(SameBits(got.thickness, want.thickness));
  EXPECT_TRUE(SameBits(got.color, want.color));
  EXPECT_EQ(got.dropped, 0);
}

template <typename T>
void Put(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// A read that fails: InvalidArgument, "hair file: " first, `out` emptied.
std::string ReadError(HairFileFormat format, const std::string& bytes) {
  StrandSet out = MakeStrands(2, true, true, 1);  // not empty before
  const Status s = ReadHairFile(format, bytes, &out);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(StartsWith(s.message(), "hair file: ")) << s.message();
  EXPECT_TRUE(out.points_per_strand.empty() && out.position.empty() && out.thickness.empty() &&
              out.color.empty() && out.dropped == 0);
  return s.message();
}

// The .hair header: counts, flags, default segments; defaults; info.
std::string CyHeader(uint32_t strands, uint32_t points, uint32_t flags, uint32_t segments = 0) {
  std::string h = "HAIR";
  Put(&h, strands), Put(&h, points), Put(&h, flags), Put(&h, segments);
  for (const float v : {1.0f, 0.0f, 1.0f, 1.0f, 1.0f}) Put(&h, v);
  h.resize(128, '\0');
  return h;
}

TEST(HairFile, FormatNames) {
  for (const HairFileFormat f : kFormats) {
    HairFileFormat parsed = HairFileFormat::kCyHair;
    ASSERT_TRUE(ParseHairFileFormat(HairFileFormatName(f), &parsed));
    EXPECT_EQ(parsed, f);
  }
  EXPECT_STREQ(HairFileFormatName(HairFileFormat::kCyHair), "hair");
  EXPECT_STREQ(HairFileFormatName(HairFileFormat::kUscData), "data");
  EXPECT_STREQ(HairFileFormatName(HairFileFormat::kPly), "ply");
  HairFileFormat f;
  EXPECT_FALSE(ParseHairFileFormat("obj", &f));
  EXPECT_FALSE(ParseHairFileFormat(".hair", &f));
}

TEST(HairFile, CyHairAndPlyRoundTripEveryBitWithAndWithoutThicknessAndColour) {
  for (const HairFileFormat f : {HairFileFormat::kCyHair, HairFileFormat::kPly}) {
    for (const bool thickness : {false, true}) {
      for (const bool color : {false, true}) {
        SCOPED_TRACE(testing::Message()
                     << HairFileFormatName(f) << " thickness " << thickness << " colour " << color);
        const StrandSet want = MakeStrands(50, thickness, color, 7);
        std::string bytes;
        ASSERT_TRUE(WriteHairFile(f, want, &bytes).ok());
        if (f == HairFileFormat::kCyHair) {
          EXPECT_EQ(bytes.substr(0, 4), "HAIR");
          EXPECT_EQ(bytes.substr(40, 8), std::string("hairsim\0", 8));  // the info text
        }
        StrandSet got;
        ASSERT_TRUE(ReadHairFile(f, bytes, &got).ok());
        ExpectSameStrands(want, got);
      }
    }
  }
}

TEST(HairFile, DataRoundTripsPositions) {
  StrandSet want = MakeStrands(50, true, true, 11);
  std::string bytes;
  ASSERT_TRUE(WriteHairFile(HairFileFormat::kUscData, want, &bytes).ok());
  StrandSet got;
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kUscData, bytes, &got).ok());
  want.thickness.clear();  // the format holds neither
  want.color.clear();
  ExpectSameStrands(want, got);
}

TEST(HairFile, AnEmptySetRoundTrips) {
  for (const HairFileFormat f : kFormats) {
    std::string bytes;
    ASSERT_TRUE(WriteHairFile(f, StrandSet{}, &bytes).ok());
    StrandSet got = MakeStrands(1, false, false, 1);
    ASSERT_TRUE(ReadHairFile(f, bytes, &got).ok()) << HairFileFormatName(f);
    EXPECT_EQ(got.StrandCount(), 0);
    EXPECT_TRUE(got.position.empty());
  }
}

TEST(HairFile, CyHairWithoutSegmentsArrayUsesTheDefault) {
  // Two strands of 3 segments (4 points), positions only; transparency skipped.
  std::string f = CyHeader(2, 8, 2 | 8, 3);
  for (int i = 0; i < 24; ++i) Put(&f, static_cast<float>(i));
  for (int i = 0; i < 8; ++i) Put(&f, 0.5f);
  StrandSet got;
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kCyHair, f, &got).ok());
  EXPECT_EQ(got.points_per_strand, (std::vector<int>{4, 4}));
  EXPECT_EQ(got.position[23], 23.0f);
  EXPECT_TRUE(got.thickness.empty() && got.color.empty());
}

// An ASCII PLY with extra vertex properties of several types, a per-vertex
// strand_index, and a face element with a list property after the vertices.
TEST(HairFile, AsciiPlyWithStrandIndexAndOtherProperties) {
  const std::string ply =
      "ply\r\n"
      "format ascii 1.0\n"
      "comment by hand\n"
      "element vertex 7\n"
      "property float x\nproperty float nx\nproperty float y\nproperty float z\n"
      "property float ny\nproperty float nz\nproperty uchar flag\nproperty int strand_index\n"
      "element face 2\n"
      "property list uchar int vertex_indices\n"
      "property short tag\n"
      "end_header\n"
      "0 1 0.1 0.2 1 1 255 5\n"
      "1 1 1.1 1.2 1 1 0 5\n"
      "2 1 2.1 2.2 1 1 0 5\n"
      "3 1 3.1 3.2 1 1 7 -2\n"
      "4 1 4.1 4.2 1 1 7 -2\n"
      "5 1 5.1 5.2 1 1 7 -2\n"
      "6 1 6.1 6.2 1 1 7 -2\n"
      "3 0 1 2 -7\n"
      "4 3 4 5 6 8\n";
  StrandSet got;
  const Status s = ReadHairFile(HairFileFormat::kPly, ply, &got);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(got.points_per_strand, (std::vector<int>{3, 4}));
  ASSERT_EQ(got.position.size(), 21u);
  for (int v = 0; v < 7; ++v) {
    EXPECT_EQ(got.position[3 * v], static_cast<float>(v));
    EXPECT_EQ(got.position[3 * v + 1], std::stof(std::to_string(v) + ".1"));
    EXPECT_EQ(got.position[3 * v + 2], std::stof(std::to_string(v) + ".2"));
  }
  EXPECT_EQ(got.dropped, 0);
}

// A strand element with vertex_count, before the vertex element.
TEST(HairFile, AsciiPlyWithStrandElementVertexCount) {
  const std::string ply =
      "ply\nformat ascii 1.0\n"
      "element curve 3\nproperty float width\nproperty uint vertex_count\n"
      "element vertex 8\nproperty double z\nproperty double y\nproperty double x\n"
      "end_header\n"
      "0.5 3\n0.5 1\n0.5 4\n"
      "0 0 0\n0 0 1\n0 0 2\n"
      "9 9 9\n"
      "1 0 0\n1 0 1\n1 0 2\n1 0 3\n";
  StrandSet got;
  const Status s = ReadHairFile(HairFileFormat::kPly, ply, &got);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(got.points_per_strand, (std::vector<int>{3, 4}));
  EXPECT_EQ(got.dropped, 1);  // the strand of one point
  ASSERT_EQ(got.position.size(), 21u);
  EXPECT_EQ(got.position[6], 2.0f);   // x of the first strand's last point (z, y, x order)
  EXPECT_EQ(got.position[11], 1.0f);  // z of the second strand's first point
  EXPECT_EQ(got.position[18], 3.0f);
}

// A strand element with segment_count: a strand has one point more.
TEST(HairFile, AsciiPlyWithSegmentCount) {
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
      "property float z\nelement strands 1\nproperty ushort segments\nend_header\n"
      "0 0 0 1 1 1 2 2 2\n2\n";
  StrandSet got;
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kPly, ply, &got).ok());
  EXPECT_EQ(got.points_per_strand, (std::vector<int>{3}));
}

// A binary PLY: double x, y, z, extra int and uchar properties, a face list
// element, a strand element with segment_count and another property.
std::string BinaryPly() {
  std::string f =
      "ply\nformat binary_little_endian 1.0\ncomment made by the test\n"
      "element vertex 7\nproperty double x\nproperty int label\nproperty double y\n"
      "property double z\nproperty uchar flag\n"
      "element face 1\nproperty list uchar int vertex_indices\n"
      "element strand 2\nproperty float width\nproperty int segment_count\n"
      "end_header\n";
  for (int v = 0; v < 7; ++v) {
    Put(&f, 0.25 * v), Put(&f, int32_t{-1000 * v}), Put(&f, 1.0 / 3.0 + v), Put(&f, -2.0 * v);
    Put(&f, uint8_t{200});
  }
  Put(&f, uint8_t{3}), Put(&f, int32_t{0}), Put(&f, int32_t{1}), Put(&f, int32_t{2});
  Put(&f, 0.1f), Put(&f, int32_t{2}), Put(&f, 0.1f), Put(&f, int32_t{3});
  return f;
}

TEST(HairFile, BinaryPlyWithDoublesAndExtraProperties) {
  StrandSet got;
  const Status s = ReadHairFile(HairFileFormat::kPly, BinaryPly(), &got);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(got.points_per_strand, (std::vector<int>{3, 4}));
  ASSERT_EQ(got.position.size(), 21u);
  for (int v = 0; v < 7; ++v) {
    EXPECT_EQ(got.position[3 * v], static_cast<float>(0.25 * v));
    EXPECT_EQ(got.position[3 * v + 1], static_cast<float>(1.0 / 3.0 + v));
    EXPECT_EQ(got.position[3 * v + 2], static_cast<float>(-2.0 * v));
  }
}

TEST(HairFile, BinaryPlyWithPerVertexStrandId) {
  std::string f =
      "ply\nformat binary_little_endian 1.0\nelement vertex 6\nproperty float x\n"
      "property float y\nproperty float z\nproperty ushort strand_id\nend_header\n";
  for (int v = 0; v < 6; ++v)
    Put(&f, float(v)), Put(&f, 0.0f), Put(&f, 0.0f), Put(&f, uint16_t(v < 3 ? 40000 : 2));
  StrandSet got;
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kPly, f, &got).ok());
  EXPECT_EQ(got.points_per_strand, (std::vector<int>{3, 3}));
  EXPECT_EQ(got.position[9], 3.0f);
}

TEST(HairFile, ShortAndNonFiniteStrandsAreDroppedAndCounted) {
  // .data: 0 and 1 points, a NaN, an infinity, and three good strands (2 points is one).
  std::string data;
  Put(&data, int32_t{7});
  auto strand = [&](int n, float bad) {
    Put(&data, int32_t{n});
    for (int k = 0; k < 3 * n; ++k) Put(&data, k == 4 ? bad : static_cast<float>(n * 100 + k));
  };
  strand(0, 0), strand(1, 0), strand(4, 0), strand(2, 0);
  strand(5, std::nanf("")), strand(3, std::numeric_limits<float>::infinity()), strand(3, 0);
  StrandSet got;
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kUscData, data, &got).ok());
  EXPECT_EQ(got.points_per_strand, (std::vector<int>{4, 2, 3}));
  EXPECT_EQ(got.dropped, 4);
  ASSERT_EQ(got.position.size(), 27u);
  EXPECT_EQ(got.position[0], 400.0f);
  EXPECT_EQ(got.position[12], 200.0f);
  EXPECT_EQ(got.position[18], 300.0f);

  // .hair with thickness and colour: the dropped strands' values go too.
  const StrandSet good = MakeStrands(3, true, true, 5);
  StrandSet in = good;
  in.points_per_strand.insert(in.points_per_strand.begin() + 1, 2);  // 1 with a NaN
  in.position.insert(in.position.begin() + 3 * good.points_per_strand[0],
                     {9, 9, 9, 9, std::nanf(""), 9});
  in.thickness.insert(in.thickness.begin() + good.points_per_strand[0], 2, 9.0f);
  in.color.insert(in.color.begin() + 3 * good.points_per_strand[0], 6, 9.0f);
  in.points_per_strand.push_back(3);  // and a NaN one at the end
  in.position.insert(in.position.end(), {0, 0, 0, 0, std::nanf(""), 0, 0, 0, 0});
  in.thickness.insert(in.thickness.end(), 3, 1.0f);
  in.color.insert(in.color.end(), 9, 1.0f);
  std::string bytes;
  ASSERT_TRUE(WriteHairFile(HairFileFormat::kCyHair, in, &bytes).ok());
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kCyHair, bytes, &got).ok());
  EXPECT_EQ(got.dropped, 2);
  got.dropped = 0;
  ExpectSameStrands(good, got);

  // PLY per-vertex: a one-point strand between two good ones.
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 7\nproperty float x\nproperty float y\n"
      "property float z\nproperty int strand\nend_header\n"
      "0 0 0 1\n0 0 1 1\n0 0 2 1\n5 5 5 2\n1 0 0 3\n1 0 1 3\n1 0 2 3\n";
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kPly, ply, &got).ok());
  EXPECT_EQ(got.points_per_strand, (std::vector<int>{3, 3}));
  EXPECT_EQ(got.dropped, 1);
  EXPECT_EQ(got.position[9], 1.0f);
}

// Every prefix of a valid small file: an error, or (only the whole file) OK.
TEST(HairFile, EveryTruncationIsRefused) {
  std::vector<std::pair<HairFileFormat, std::string>> files;
  for (const HairFileFormat f : kFormats) {
    std::string bytes;
    ASSERT_TRUE(WriteHairFile(f, MakeStrands(3, true, true, 3), &bytes).ok());
    files.emplace_back(f, bytes);
  }
  files.emplace_back(HairFileFormat::kPly, BinaryPly());
  files.emplace_back(HairFileFormat::kPly,
                     "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                     "property float y\nproperty float z\nproperty int strand\n"
                     "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                     "0 0 0 1\n0 0 1 1\n0 0 2 1\n3 0 1 2\n");
  for (const auto& [format, bytes] : files) {
    SCOPED_TRACE(HairFileFormatName(format));
    StrandSet whole;
    ASSERT_TRUE(ReadHairFile(format, bytes, &whole).ok());
    for (size_t n = 0; n < bytes.size(); ++n) {
      StrandSet got;
      const Status s = ReadHairFile(format, bytes.substr(0, n), &got);
      if (s.ok()) {
        // An ASCII file without its last newline is still whole.
        EXPECT_TRUE(bytes.find("format ascii") != std::string::npos && n + 1 == bytes.size()) << n;
        continue;
      }
      EXPECT_TRUE(StartsWith(s.message(), "hair file: ")) << s.message();
      EXPECT_TRUE(got.points_per_strand.empty() && got.position.empty());
    }
  }
}

TEST(HairFile, WrongMagicIsRefused) {
  std::string hair;
  ASSERT_TRUE(WriteHairFile(HairFileFormat::kCyHair, MakeStrands(2, false, false, 2), &hair).ok());
  hair[3] = 'X';
  EXPECT_NE(ReadError(HairFileFormat::kCyHair, hair).find("HAIR"), std::string::npos);
  EXPECT_NE(ReadError(HairFileFormat::kPly, "plx\nformat ascii 1.0\nend_header\n").find("PLY"),
            std::string::npos);
  EXPECT_NE(ReadError(HairFileFormat::kPly, BinaryPly().substr(4)).find("PLY"), std::string::npos);
  // A .hair file read as .data: its magic is a huge strand count.
  ReadError(HairFileFormat::kUscData, hair);
}

TEST(HairFile, CyHairPointCountMismatchNamesBothNumbers) {
  std::string f = CyHeader(2, 9, 1 | 2);
  Put(&f, uint16_t{3}), Put(&f, uint16_t{3});
  f.append(9 * 12, '\0');
  const std::string why = ReadError(HairFileFormat::kCyHair, f);
  EXPECT_NE(why.find("9 points"), std::string::npos) << why;
  EXPECT_NE(why.find("8"), std::string::npos) << why;
}

TEST(HairFile, CyHairWithoutPointsArrayIsRefused) {
  std::string f = CyHeader(1, 3, 1);
  Put(&f, uint16_t{2});
  EXPECT_NE(ReadError(HairFileFormat::kCyHair, f).find("points array"), std::string::npos);
}

TEST(HairFile, TrailingBytesAreRefused) {
  for (const HairFileFormat f : kFormats) {
    std::string bytes;
    ASSERT_TRUE(WriteHairFile(f, MakeStrands(2, false, false, 2), &bytes).ok());
    EXPECT_NE(ReadError(f, bytes + "x").find("1 bytes after"), std::string::npos);
  }
}

// A declared count refused before any allocation near it (the biggest one
// stays under 64 KiB) and quickly.
TEST(HairFile, HugeDeclaredCountsAreRefusedWithoutALargeAllocation) {
  std::vector<std::pair<HairFileFormat, std::string>> files;
  std::string data;
  Put(&data, uint32_t{0xFFFFFFFF});  // -1 as an int32
  files.emplace_back(HairFileFormat::kUscData, data);
  data.clear();
  Put(&data, int32_t{0x7FFFFFFF});
  files.emplace_back(HairFileFormat::kUscData, data + std::string(64, '\0'));
  data.clear();
  Put(&data, int32_t{3'000'000});  // within the limit, more than the bytes hold
  files.emplace_back(HairFileFormat::kUscData, data + std::string(64, '\0'));
  data.clear();
  Put(&data, int32_t{1}), Put(&data, int32_t{60'000'000});  // one strand, 60M points
  files.emplace_back(HairFileFormat::kUscData, data + std::string(64, '\0'));
  files.emplace_back(HairFileFormat::kCyHair, CyHeader(0xFFFFFFFF, 3, 2));
  files.emplace_back(HairFileFormat::kCyHair, CyHeader(1, 0xFFFFFFFF, 2));
  files.emplace_back(HairFileFormat::kCyHair, CyHeader(4'000'000, 60'000'000, 3) + "abcd");
  files.emplace_back(HairFileFormat::kCyHair, CyHeader(1, 60'000'000, 2, 59'999'999) + "abcd");
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  files.emplace_back(HairFileFormat::kPly, "ply\nformat ascii 1.0\nelement vertex 99999999999\n" +
                                               xyz + "property int strand\nend_header\n1 2 3 4\n");
  files.emplace_back(HairFileFormat::kPly,
                     "ply\nformat binary_little_endian 1.0\nelement vertex 60000000\n" + xyz +
                         "property int strand\nend_header\n" + std::string(64, '\0'));
  files.emplace_back(HairFileFormat::kPly,
                     "ply\nformat binary_little_endian 1.0\nelement vertex 0\n" + xyz +
                         "element strand 3999999\nproperty int count\nend_header\n");
  files.emplace_back(HairFileFormat::kPly,
                     "ply\nformat ascii 1.0\nelement vertex 0\n" + xyz +
                         "element strand 99999999999999999999999\nproperty int count\n"
                         "end_header\n");
  files.emplace_back(HairFileFormat::kPly,
                     "ply\nformat binary_little_endian 1.0\nelement vertex 0\n" + xyz +
                         "property int strand\nelement face 18446744073709551615\n"
                         "property list uint int vertex_indices\nend_header\n\xff\xff\xff\xff");
  // The count sees the reader's allocations: a real file of 3000 points
  // allocates its 36000 bytes of positions.
  std::string real;
  StrandSet control;
  control.points_per_strand = {3000};
  control.position.assign(9000, 1.0f);
  ASSERT_TRUE(WriteHairFile(HairFileFormat::kUscData, control, &real).ok());
  largest_allocation = 0;
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kUscData, real, &control).ok());
  EXPECT_GE(largest_allocation.load(), 36000u);
  for (const auto& [format, bytes] : files) {
    SCOPED_TRACE(bytes.substr(0, 60));
    largest_allocation = 0;
    const std::string why = ReadError(format, bytes);
    EXPECT_LT(largest_allocation.load(), 64u << 10) << why;
  }
}

TEST(HairFile, PlyBigEndianIsRefusedByName) {
  const std::string why = ReadError(HairFileFormat::kPly,
                                    "ply\nformat binary_big_endian 1.0\nelement vertex 0\n"
                                    "property float x\nend_header\n");
  EXPECT_NE(why.find("binary_big_endian"), std::string::npos) << why;
}

TEST(HairFile, PlyStrandIdsMustBeConsecutive) {
  const std::string why = ReadError(HairFileFormat::kPly,
                                    "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\n"
                                    "property float y\nproperty float z\nproperty int strand\n"
                                    "end_header\n0 0 0 1\n0 0 1 1\n0 0 2 2\n0 0 3 2\n0 0 4 1\n");
  EXPECT_NE(why.find("consecutive"), std::string::npos) << why;
  EXPECT_NE(why.find("vertex 4"), std::string::npos) << why;
}

TEST(HairFile, PlyInconsistenciesAreRefused) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 3\n";
  const std::string xyz = "property float x\nproperty float y\nproperty float z\n";
  const std::string body = "0 0 0\n0 0 1\n0 0 2\n";
  struct Case {
    std::string file, says;
  } cases[] = {
      {head + xyz + "element strand 1\nproperty int vertex_count\nend_header\n" + body + "4\n",
       "the strands' counts add up to 4 points, the vertex element has 3"},
      {head + xyz + "end_header\n" + body, "no strands"},
      {head + xyz + "end_header\n" + body, "the file has vertex(x, y, z)"},
      {head + xyz + "element strand 1\nproperty float nsegs\nend_header\n" + body + "2\n",
       "strand property nsegs is a strand's count and must be an int type"},
      {head + xyz + "element edge 2\nproperty int vertex1\nproperty int vertex2\nend_header\n" +
           body + "0 1\n1 3\n",
       "edge 1 joins vertex 3, outside the 3 vertices"},
      {head + xyz + "element edge 3\nproperty int vertex1\nproperty int vertex2\nend_header\n" +
           body + "0 1\n1 2\n2 0\n",
       "close a loop"},
      {head + xyz + "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n" +
           body + "1 1\n",
       "joins vertex 1 to itself"},
      {head + "property float x\nproperty float y\nproperty int strand\nend_header\n",
       "lacks x, y or z"},
      {head + "property list uchar float x\nproperty float y\nproperty float z\n"
              "property int strand\nend_header\n",
       "vertex property x is a list, not a number"},
      {head + xyz + "property float strand\nend_header\n", "must be an int type"},
      {head + xyz + "property int strand\nend_header\n0 0 0 1\n0 0 1 1\n0 0 x 1\n",
       "'x' is not a number"},
      {head + xyz + "property uchar strand\nend_header\n0 0 0 1\n0 0 1 1\n0 0 2 256\n",
       "'256' is not a value"},
      {head + xyz + "property int strand\nend_header\n" + "0 0 0 1\n0 0 1 1\n0 0 2 1\n9\n",
       "after the last element"},
      {head + xyz + "property int strand\nend_header\n0 0 0 1\n0 0 1 1\n0 0 2      \n",
       "the data ends"},
      {head + xyz +
           "property int strand\nelement face 1\nproperty list char int v\n"
           "end_header\n0 0 0 1\n0 0 1 1\n0 0 2 1\n-1\n",
       "negative list length"},
      {"ply\nelement vertex 3\nend_header\n", "before the format line"},
      {"ply\nformat ascii 2.0\nend_header\n", "format <encoding> 1.0"},
      {"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "a property before any element"},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty list int x\nend_header\n",
       "property list <int type>"},
      {"ply\nformat ascii 1.0\nelement vertex 3\nproperty real x\nend_header\n",
       "property <type> <name>"},
      {"ply\nformat ascii 1.0\nelemnt vertex 3\nend_header\n", "line 3: unknown keyword"},
      {"ply\nformat ascii 1.0\nelement vertex 3\n", "no end_header"},
  };
  for (const Case& c : cases) {
    const std::string why = ReadError(HairFileFormat::kPly, c.file);
    EXPECT_NE(why.find(c.says), std::string::npos) << why << "\nwanted: " << c.says;
  }
}

TEST(HairFile, DataAndCyHairInconsistenciesAreRefused) {
  std::string data;
  Put(&data, int32_t{2}), Put(&data, int32_t{3});
  data.append(36, '\0');
  Put(&data, int32_t{-4});
  EXPECT_NE(ReadError(HairFileFormat::kUscData, data).find("strand 1 of 2: negative point count"),
            std::string::npos);
  data.resize(44);
  Put(&data, int32_t{3});
  data.append(20, '\0');
  EXPECT_NE(ReadError(HairFileFormat::kUscData, data)
                .find("truncated: strand 1 of 2 needs 36 bytes, 20 left"),
            std::string::npos);
  std::string hair = CyHeader(1, 3, 1 | 2 | 16);
  Put(&hair, uint16_t{2});
  hair.append(36 + 20, '\0');
  EXPECT_NE(ReadError(HairFileFormat::kCyHair, hair)
                .find("truncated: the colour array needs 36 bytes, 20 left"),
            std::string::npos);
  EXPECT_NE(ReadError(HairFileFormat::kCyHair, "HAIR").find("128"), std::string::npos);
}

TEST(HairFile, WritersRefuseInconsistentSets) {
  const StrandSet good = MakeStrands(3, true, true, 9);
  struct Case {
    StrandSet set;
    std::string says;
  };
  std::vector<Case> cases;
  cases.push_back({good, "position values"});
  cases.back().set.position.pop_back();
  cases.push_back({good, "thickness values"});
  cases.back().set.thickness.push_back(1);
  cases.push_back({good, "colour values"});
  cases.back().set.color.resize(3);
  cases.push_back({good, "strand 1 has 1 points"});
  cases.back().set.points_per_strand[1] = 1;
  cases.push_back({good, "strand 0 has -3 points"});
  cases.back().set.points_per_strand[0] = -3;
  for (const HairFileFormat f : kFormats) {
    for (const Case& c : cases) {
      std::string out = "old";
      const Status s = WriteHairFile(f, c.set, &out);
      EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
      EXPECT_TRUE(StartsWith(s.message(), "hair file: ")) << s.message();
      // Thickness and colour are checked even where the format leaves them out.
      EXPECT_NE(s.message().find(c.says), std::string::npos) << s.message();
      EXPECT_TRUE(out.empty());
    }
  }
  // A two-point strand can be written (and is dropped on reading).
  StrandSet two = good;
  two.points_per_strand[0] = 2;
  two.points_per_strand[1] += good.points_per_strand[0] - 2;
  std::string out;
  EXPECT_TRUE(WriteHairFile(HairFileFormat::kPly, two, &out).ok());
}

// A strand of more than 65536 points needs the header's default segment
// count: it can be written only when all strands are as long.
TEST(HairFile, CyHairStrandsOfMoreThan65536Points) {
  StrandSet s;
  s.points_per_strand = {65536, 3};
  s.position.assign(3 * 65539, 0.5f);
  std::string out;
  StrandSet back;
  ASSERT_TRUE(WriteHairFile(HairFileFormat::kCyHair, s, &out).ok());
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kCyHair, out, &back).ok());
  EXPECT_EQ(back.points_per_strand, s.points_per_strand);
  s.points_per_strand = {65537, 3};
  s.position.assign(3 * 65540, 0.5f);
  const Status st = WriteHairFile(HairFileFormat::kCyHair, s, &out);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("strand 0 has 65537 points"), std::string::npos) << st.message();
  EXPECT_NE(st.message().find("65536"), std::string::npos) << st.message();
  EXPECT_TRUE(WriteHairFile(HairFileFormat::kUscData, s, &out).ok());  // .data holds it
  s.points_per_strand = {70000, 70000};
  s.position.assign(3 * 140000, 0.25f);
  ASSERT_TRUE(WriteHairFile(HairFileFormat::kCyHair, s, &out).ok());
  EXPECT_EQ(out[12] & 1, 0);  // no segments array
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kCyHair, out, &back).ok());
  ExpectSameStrands(s, back);
}

}  // namespace
}  // namespace hairsim
