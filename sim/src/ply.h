// PLY (ascii and binary little-endian): the header's elements and
// properties, and readers of the values of its body, for the files hairsim
// reads (hair strands, head meshes). What a reader keeps of which element
// is its own; each checks declared counts against the bytes left
// (MinPlyInstanceBytes) before sizing anything by them.
#pragma once

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "byte_cursor.h"
#include "hairsim/sim/status.h"

namespace hairsim {

enum class PlyType : uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat, kDouble };

bool ParsePlyType(std::string_view name, PlyType* t);
size_t PlySize(PlyType t);
bool PlyIsInt(PlyType t);

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat;  // a scalar's type, or a list's item type
  bool list = false;
  PlyType count_type = PlyType::kUint8;  // a list's length type (an int type)
};
struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};
struct PlyHeader {
  bool binary = false;  // binary_little_endian; else ascii
  std::vector<PlyElement> elements;
  size_t body = 0;  // offset of the first byte after the end_header line
};

// The header of `bytes`; the message says what is wrong (no "ply" line,
// no end_header, a bad line and its number).
Status ParsePlyHeader(std::string_view bytes, PlyHeader* h);

// The fewest bytes one instance of `e` takes in the body: each value's
// size, or in ASCII a word of one character and a separator each (the last
// word of the file needs no separator: one byte of slack).
uint64_t MinPlyInstanceBytes(const PlyElement& e, bool binary);
// Whether `e` has no list properties.
bool NoList(const PlyElement& e);

// The words of a line, split at spaces and tabs (PLY header lines, OBJ
// lines; each reader drops a line's trailing carriage return first).
std::vector<std::string_view> SplitWords(std::string_view line);

// Empty when the body left in `src` can hold e.count instances of `e`,
// else why not ("truncated: ..."): checked before anything is sized by
// the count.
template <typename Source>
std::string PlyCountUnfit(const PlyElement& e, const Source& src) {
  const uint64_t min_bytes = MinPlyInstanceBytes(e, Source::kBinary);
  if (e.count <= (src.left() + (Source::kBinary ? 0 : 1)) / min_bytes) return "";
  return "truncated: " + std::to_string(e.count) + " " + e.name + " elements need at least " +
         std::to_string(min_bytes) + " bytes each, " + std::to_string(src.left()) + " left";
}

// Values of a binary little-endian PLY body.
class PlyBinary {
 public:
  static constexpr bool kBinary = true;
  explicit PlyBinary(std::string_view body) : c_(body) {}
  size_t left() const { return c_.left(); }
  // One value of type t into v (exact: every PLY int fits a double).
  bool Read(PlyType t, double* v) {
    switch (t) {
      case PlyType::kInt8:
        return Get<int8_t>(v);
      case PlyType::kUint8:
        return Get<uint8_t>(v);
      case PlyType::kInt16:
        return Get<int16_t>(v);
      case PlyType::kUint16:
        return Get<uint16_t>(v);
      case PlyType::kInt32:
        return Get<int32_t>(v);
      case PlyType::kUint32:
        return Get<uint32_t>(v);
      case PlyType::kFloat:
        return Get<float>(v);
      case PlyType::kDouble:
        return Get<double>(v);
    }
    return false;
  }
  bool SkipValues(PlyType t, uint64_t n) {
    if (n > c_.left() / PlySize(t)) return Fail();
    return c_.Skip(n * PlySize(t));
  }
  bool SkipBytes(uint64_t n) { return c_.Skip(n) || Fail(); }
  bool AtEnd() const { return c_.left() == 0; }
  const std::string& error() const { return error_; }

 private:
  template <typename T>
  bool Get(double* v) {
    T x;
    if (!c_.Get(&x)) return Fail();
    *v = static_cast<double>(x);
    return true;
  }
  bool Fail() {
    error_ = "truncated (" + std::to_string(c_.left()) + " bytes left)";
    return false;
  }
  Cursor c_;
  std::string error_;
};

// Values of an ASCII PLY body: words separated by white space (lines are
// not told apart), each parsed as its property's type.
class PlyAscii {
 public:
  static constexpr bool kBinary = false;
  explicit PlyAscii(std::string_view body) : text_(body) {}
  size_t left() const { return text_.size() - pos_; }
  bool Read(PlyType t, double* v) {
    const std::string_view w = NextWord();
    if (w.empty()) return Fail("the data ends");
    const char* end = w.data() + w.size();
    if (PlyIsInt(t)) {
      int64_t i = 0;
      const auto r = std::from_chars(w.data(), end, i);
      if (r.ec != std::errc() || r.ptr != end || !FitsInt(t, i))
        return Fail(std::string("'").append(w).append("' is not a value of its int type"));
      *v = static_cast<double>(i);
      return true;
    }
    if (t == PlyType::kFloat && ParseFloat<float>(w, v)) return true;
    if (ParseFloat<double>(w, v)) return true;
    return Fail(std::string("'").append(w).append("' is not a number"));
  }
  bool SkipValues(PlyType t, uint64_t n) {
    double v = 0;
    for (uint64_t i = 0; i < n; ++i)
      if (!Read(t, &v)) return false;
    return true;
  }
  bool AtEnd() {
    SkipSpace();
    return pos_ == text_.size();
  }
  const std::string& error() const { return error_; }

 private:
  static bool FitsInt(PlyType t, int64_t i) {
    constexpr int64_t kMin[] = {-128, 0, -32768, 0, INT32_MIN, 0};
    constexpr int64_t kMax[] = {127, 255, 32767, 65535, INT32_MAX, UINT32_MAX};
    const int k = static_cast<int>(t);
    return i >= kMin[k] && i <= kMax[k];
  }
  // A float word read as T (a float value as a float, so that its
  // rounding is the float's own); false when it is not one.
  template <typename T>
  static bool ParseFloat(std::string_view w, double* v) {
    T x = 0;
    const auto r = std::from_chars(w.data(), w.data() + w.size(), x);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size()) return false;
    *v = static_cast<double>(x);
    return true;
  }
  static bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
  void SkipSpace() {
    while (pos_ < text_.size() && IsSpace(text_[pos_])) ++pos_;
  }
  std::string_view NextWord() {
    SkipSpace();
    const size_t start = pos_;
    while (pos_ < text_.size() && !IsSpace(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  bool Fail(std::string why) {
    error_ = std::move(why);
    return false;
  }
  std::string_view text_;
  size_t pos_ = 0;
  std::string error_;
};

}  // namespace hairsim
