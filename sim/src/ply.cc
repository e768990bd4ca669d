#include "ply.h"

#include <algorithm>
#include <utility>

namespace hairsim {
namespace {

bool IsBlank(char c) {
  return c == ' ' || c == '\t';
}

bool ParseCount(std::string_view s, uint64_t* v) {
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && end == s.data() + s.size();
}

// One header line (its words, at least one) into `h`: what is wrong with
// it, or empty.
std::string ParsePlyLine(const std::vector<std::string_view>& w, bool* have_format, PlyHeader* h) {
  const std::string_view key = w[0];
  if (key == "comment" || key == "obj_info") return "";
  if (key == "format") {
    if (*have_format) return "a second format line";
    if (w.size() != 3 || w[2] != "1.0") return "needs 'format <encoding> 1.0'";
    if (w[1] == "binary_big_endian")
      return "binary_big_endian is not supported (ascii and binary_little_endian are)";
    if (w[1] != "ascii" && w[1] != "binary_little_endian")
      return "unknown encoding '" + std::string(w[1]) + "'";
    h->binary = w[1] == "binary_little_endian";
    *have_format = true;
    return "";
  }
  if (!*have_format) return std::string("'").append(key).append("' before the format line");
  if (key == "element") {
    PlyElement e;
    if (w.size() != 3 || !ParseCount(w[2], &e.count)) return "needs 'element <name> <count>'";
    e.name = w[1];
    h->elements.push_back(std::move(e));
    return "";
  }
  if (key == "property") {
    if (h->elements.empty()) return "a property before any element";
    PlyProperty p;
    p.list = w.size() == 5 && w[1] == "list";
    if (p.list && (!ParsePlyType(w[2], &p.count_type) || !PlyIsInt(p.count_type) ||
                   !ParsePlyType(w[3], &p.type)))
      return "needs 'property list <int type> <type> <name>'";
    if (!p.list && (w.size() != 3 || !ParsePlyType(w[1], &p.type)))
      return "needs 'property <type> <name>' or 'property list <int type> <type> <name>'";
    p.name = w.back();
    h->elements.back().properties.push_back(std::move(p));
    return "";
  }
  return std::string("unknown keyword '").append(key).append("'");
}

}  // namespace

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !IsBlank(line[i])) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

bool ParsePlyType(std::string_view name, PlyType* t) {
  static constexpr std::pair<std::string_view, PlyType> kNames[] = {
      {"char", PlyType::kInt8},     {"int8", PlyType::kInt8},     {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},   {"short", PlyType::kInt16},   {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16}, {"uint16", PlyType::kUint16}, {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},   {"uint", PlyType::kUint32},   {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat},   {"float32", PlyType::kFloat}, {"double", PlyType::kDouble},
      {"float64", PlyType::kDouble}};
  for (const auto& [n, type] : kNames) {
    if (n == name) {
      *t = type;
      return true;
    }
  }
  return false;
}
size_t PlySize(PlyType t) {
  constexpr size_t kSizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
  return kSizes[static_cast<int>(t)];
}
bool PlyIsInt(PlyType t) {
  return t != PlyType::kFloat && t != PlyType::kDouble;
}

Status ParsePlyHeader(std::string_view bytes, PlyHeader* h) {
  size_t pos = 0;
  bool have_format = false;
  for (int line_no = 1;; ++line_no) {
    const size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos)
      return InvalidArgument(line_no == 1 ? "not a PLY file (no 'ply' line)"
                                          : "truncated: the ply header has no end_header line");
    std::string_view line = bytes.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = eol + 1;
    if (line_no == 1) {
      if (line != "ply") return InvalidArgument("not a PLY file (no 'ply' line)");
      continue;
    }
    const std::vector<std::string_view> words = SplitWords(line);
    if (words.empty()) continue;
    if (words[0] == "end_header" && words.size() == 1) {
      if (!have_format) return InvalidArgument("ply header without a format line");
      h->body = pos;
      return Status::Ok();
    }
    if (const std::string why = ParsePlyLine(words, &have_format, h); !why.empty())
      return InvalidArgument("ply header line " + std::to_string(line_no) + ": " + why);
  }
}

uint64_t MinPlyInstanceBytes(const PlyElement& e, bool binary) {
  if (!binary) return 2 * e.properties.size();
  uint64_t n = 0;
  for (const PlyProperty& p : e.properties) n += PlySize(p.list ? p.count_type : p.type);
  return n;
}

bool NoList(const PlyElement& e) {
  return std::none_of(e.properties.begin(), e.properties.end(),
                      [](const PlyProperty& p) { return p.list; });
}

}  // namespace hairsim
