// PLY strands: which properties of which elements hold the strands, in the
// layouts hair tools write, then the body read into RawStrands.
//
// A strand's points are the vertex element's x, y, z, found one of three
// ways, the first the file allows:
//  - a strand element's count, segments or points, under the names tools
//    give it (hapPLY via hairutil: `element strand` / `ushort nsegs`);
//  - a per-vertex strand id, the vertices of a strand consecutive;
//  - an edge element (`vertex1`, `vertex2`, as MeshLab draws polylines):
//    strands are its chains, each from its lower-indexed end.
// Per-vertex colour (red, green, blue; ints as fractions of their type's
// range) and thickness are kept when present.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>

#include "hairsim/sim/hair_file.h"
#include "ply.h"
#include "raw_strands.h"

namespace hairsim {
namespace {

Status Bad(const std::string& why) {
  return HairFileError("ply: " + why);
}
std::string Str(uint64_t v) {
  return std::to_string(v);
}

template <size_t N>
bool IsOneOf(std::string_view s, const std::string_view (&names)[N]) {
  return std::find(names, names + N, s) != names + N;
}

// The names hair tools give what the reader looks for.
constexpr std::string_view kStrandElements[] = {"strand", "strands", "curve",
                                                "curves", "hair",    "hairs"};
constexpr std::string_view kSegmentCounts[] = {"nsegs",          "segment_count", "segments",
                                               "num_segments",   "nsegments",     "n_segments",
                                               "segment_counts", "num_segs"};
constexpr std::string_view kPointCounts[] = {
    "vertex_count", "num_vertices", "nverts",  "num_verts", "nvertices",     "n_vertices",
    "point_count",  "num_points",   "npoints", "n_points",  "vertex_counts", "count"};
constexpr std::string_view kStrandIds[] = {"strand",   "strand_index", "strand_id", "strand_idx",
                                           "curve_id", "curve_index",  "hair_id",   "hair_index"};
constexpr std::string_view kEdgeElements[] = {"edge", "edges"};
constexpr std::array<std::pair<std::string_view, std::string_view>, 3> kEdgeEnds = {
    {{"vertex1", "vertex2"}, {"v1", "v2"}, {"vertex_1", "vertex_2"}}};
constexpr std::array<std::array<std::string_view, 3>, 3> kColorNames = {
    {{"red", "green", "blue"}, {"r", "g", "b"}, {"diffuse_red", "diffuse_green", "diffuse_blue"}}};
constexpr std::string_view kThicknesses[] = {"thickness", "width", "diameter"};

// What the reader does with each property of the file.
enum class PlyRole : uint8_t {
  kSkip,
  kX,
  kY,
  kZ,
  kRed,
  kGreen,
  kBlue,
  kThickness,
  kRadius,  // half a thickness
  kStrandId,
  kStrandSegments,
  kStrandPoints,
  kEdgeFrom,
  kEdgeTo,
};
enum class StrandSource { kCount, kId, kEdges };

struct PlyPlan {
  std::vector<std::vector<PlyRole>> roles;  // per element, per property
  size_t vertex = 0;                        // index of the vertex element
  StrandSource source = StrandSource::kCount;
  bool color = false, thickness = false;  // per-vertex arrays the file has
};

// "vertex(x, y, z, red), face(list vertex_indices)": what the file has,
// for messages.
std::string Describe(const PlyHeader& h) {
  std::string out;
  for (const PlyElement& e : h.elements) {
    if (!out.empty()) out += ", ";
    out += e.name + "(";
    for (size_t i = 0; i < e.properties.size(); ++i)
      out +=
          (i ? ", " : "") + std::string(e.properties[i].list ? "list " : "") + e.properties[i].name;
    out += ")";
  }
  return out.empty() ? "no elements" : out;
}

// A colour value as a fraction: an int of its type's range (8-bit values
// in a wider signed int taken as 8-bit), a float as it is.
double ColorFraction(PlyType t, double v) {
  switch (t) {
    case PlyType::kUint16:
      return v / 65535.0;
    case PlyType::kFloat:
    case PlyType::kDouble:
      return v;
    case PlyType::kInt8:
      return v / 127.0;
    default:
      return v / 255.0;
  }
}

// Roles of the vertex element's properties; the index of its first strand
// id property in `id` (SIZE_MAX: none).
Status PlanPlyVertex(const PlyElement& e, std::vector<PlyRole>* roles, size_t* id, bool* color,
                     bool* thickness) {
  if (e.count > kMaxHairFilePoints)
    return Bad("declares " + Str(e.count) + " vertices, more than " + Str(kMaxHairFilePoints));
  constexpr PlyRole kAxes[3] = {PlyRole::kX, PlyRole::kY, PlyRole::kZ};
  bool seen[3] = {false, false, false};
  auto index_of = [&](std::string_view name) {
    for (size_t i = 0; i < e.properties.size(); ++i)
      if (e.properties[i].name == name && !e.properties[i].list) return i;
    return SIZE_MAX;
  };
  for (size_t i = 0; i < e.properties.size(); ++i) {
    const PlyProperty& p = e.properties[i];
    const int axis = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
    if (axis >= 0) {
      if (p.list) return Bad("vertex property " + p.name + " is a list, not a number");
      if (seen[axis]) return Bad("two vertex properties " + p.name);
      seen[axis] = true;
      (*roles)[i] = kAxes[axis];
    } else if (IsOneOf(p.name, kStrandIds) && *id == SIZE_MAX && !p.list) {
      *id = i;
    } else if (IsOneOf(p.name, kThicknesses) && !p.list && !*thickness) {
      (*roles)[i] = PlyRole::kThickness, *thickness = true;
    } else if (p.name == "radius" && !p.list && !*thickness) {
      (*roles)[i] = PlyRole::kRadius, *thickness = true;
    }
  }
  if (!seen[0] || !seen[1] || !seen[2])
    return Bad("the vertex element lacks x, y or z; it has " + Describe(PlyHeader{false, {e}, 0}));
  for (const auto& rgb : kColorNames) {
    const size_t r = index_of(rgb[0]), g = index_of(rgb[1]), b = index_of(rgb[2]);
    if (r == SIZE_MAX || g == SIZE_MAX || b == SIZE_MAX) continue;
    (*roles)[r] = PlyRole::kRed, (*roles)[g] = PlyRole::kGreen, (*roles)[b] = PlyRole::kBlue;
    *color = true;
    break;
  }
  return Status::Ok();
}

// The property of a strand element that counts its points (its role in
// `role`), or false when it has none.
bool FindStrandCount(const PlyElement& e, size_t* index, PlyRole* role) {
  if (!IsOneOf(e.name, kStrandElements)) return false;
  for (size_t i = 0; i < e.properties.size(); ++i) {
    const std::string& n = e.properties[i].name;
    if (IsOneOf(n, kSegmentCounts) || IsOneOf(n, kPointCounts)) {
      *index = i;
      *role = IsOneOf(n, kSegmentCounts) ? PlyRole::kStrandSegments : PlyRole::kStrandPoints;
      return true;
    }
  }
  return false;
}

// The two end properties of an edge element, or false.
bool FindEdgeEnds(const PlyElement& e, size_t* from, size_t* to) {
  if (!IsOneOf(e.name, kEdgeElements)) return false;
  for (const auto& [a, b] : kEdgeEnds) {
    *from = *to = SIZE_MAX;
    for (size_t i = 0; i < e.properties.size(); ++i) {
      if (e.properties[i].name == a) *from = i;
      if (e.properties[i].name == b) *to = i;
    }
    if (*from != SIZE_MAX && *to != SIZE_MAX) return true;
  }
  return false;
}

Status NeedsInt(const PlyElement& e, const PlyProperty& p, const char* what) {
  if (p.list || !PlyIsInt(p.type))
    return Bad(e.name + " property " + p.name + " is " + what +
               " and must be an int type (char, uchar, short, ushort, int, uint), not a " +
               (p.list ? "list" : "float"));
  return Status::Ok();
}

// Which properties the reader keeps (see the top of this file).
Status PlanPly(const PlyHeader& h, PlyPlan* plan) {
  plan->roles.resize(h.elements.size());
  size_t vertex = SIZE_MAX, strand = SIZE_MAX, count = 0, edge = SIZE_MAX, from = 0, to = 0;
  PlyRole count_role = PlyRole::kSkip;
  for (size_t e = 0; e < h.elements.size(); ++e) {
    plan->roles[e].assign(h.elements[e].properties.size(), PlyRole::kSkip);
    if (h.elements[e].name == "vertex") {
      if (vertex != SIZE_MAX) return Bad("two vertex elements");
      vertex = e;
    } else if (strand == SIZE_MAX && FindStrandCount(h.elements[e], &count, &count_role)) {
      strand = e;
    } else if (edge == SIZE_MAX && FindEdgeEnds(h.elements[e], &from, &to)) {
      edge = e;
    }
  }
  if (vertex == SIZE_MAX) return Bad("no vertex element; the file has " + Describe(h));
  size_t id = SIZE_MAX;
  if (Status s = PlanPlyVertex(h.elements[vertex], &plan->roles[vertex], &id, &plan->color,
                               &plan->thickness);
      !s.ok())
    return s;
  plan->vertex = vertex;
  if (strand != SIZE_MAX) {
    const PlyElement& e = h.elements[strand];
    if (Status s = NeedsInt(e, e.properties[count], "a strand's count"); !s.ok()) return s;
    if (e.count > kMaxHairFileStrands)
      return Bad("declares " + Str(e.count) + " strands, more than " + Str(kMaxHairFileStrands));
    plan->roles[strand][count] = count_role;
    plan->source = StrandSource::kCount;
    return Status::Ok();
  }
  if (id != SIZE_MAX) {
    const PlyElement& e = h.elements[vertex];
    if (Status s = NeedsInt(e, e.properties[id], "a strand id"); !s.ok()) return s;
    plan->roles[vertex][id] = PlyRole::kStrandId;
    plan->source = StrandSource::kId;
    return Status::Ok();
  }
  if (edge != SIZE_MAX) {
    const PlyElement& e = h.elements[edge];
    for (const size_t k : {from, to})
      if (Status s = NeedsInt(e, e.properties[k], "an edge's vertex index"); !s.ok()) return s;
    plan->roles[edge][from] = PlyRole::kEdgeFrom;
    plan->roles[edge][to] = PlyRole::kEdgeTo;
    plan->source = StrandSource::kEdges;
    return Status::Ok();
  }
  return Bad(
      "no strands: needs an element strand (or curve, hair) with a count (nsegs, "
      "segment_count, num_segments, vertex_count, num_vertices, nverts, ...), a vertex "
      "property strand_id (or strand, strand_index), or an element edge with vertex1 and "
      "vertex2; the file has " +
      Describe(h));
}

// Strands of a PLY as its body gives them.
struct PlyStrands {
  RawStrands raw;
  std::vector<std::pair<int64_t, uint64_t>> runs;  // (strand id, first vertex) of each run
  std::vector<std::array<uint32_t, 2>> edges;      // the edge element's (from, to)
};

// One element instance's kept values.
struct PlyInstance {
  float xyz[3] = {0, 0, 0};
  float rgb[3] = {0, 0, 0};
  float thickness = 0;
  double edge[2] = {0, 0};
};

// One kept value of element instance `i` (of `count`) into `at` or `out`.
Status TakePlyValue(PlyRole role, PlyType type, double v, uint64_t i, PlyInstance* at,
                    PlyStrands* out) {
  switch (role) {
    case PlyRole::kX:
    case PlyRole::kY:
    case PlyRole::kZ:
      at->xyz[static_cast<int>(role) - static_cast<int>(PlyRole::kX)] = static_cast<float>(v);
      break;
    case PlyRole::kRed:
    case PlyRole::kGreen:
    case PlyRole::kBlue:
      at->rgb[static_cast<int>(role) - static_cast<int>(PlyRole::kRed)] =
          static_cast<float>(ColorFraction(type, v));
      break;
    case PlyRole::kThickness:
      at->thickness = static_cast<float>(v);
      break;
    case PlyRole::kRadius:
      at->thickness = static_cast<float>(2.0 * v);
      break;
    case PlyRole::kStrandId: {
      const auto id = static_cast<int64_t>(v);
      if (!out->runs.empty() && out->runs.back().first == id) {
        ++out->raw.points.back();
        break;
      }
      if (out->runs.size() == kMaxHairFileStrands)
        return Bad("vertex " + Str(i) + " starts strand " + Str(kMaxHairFileStrands + 1) +
                   ", more than " + Str(kMaxHairFileStrands));
      out->runs.emplace_back(id, i);
      out->raw.points.push_back(1);
      break;
    }
    case PlyRole::kStrandSegments:
    case PlyRole::kStrandPoints:
      if (v < 0)
        return Bad("strand " + Str(i) + ": negative count " +
                   std::to_string(static_cast<int64_t>(v)));
      out->raw.points.push_back(static_cast<uint64_t>(v) + (role == PlyRole::kStrandSegments));
      break;
    case PlyRole::kEdgeFrom:
    case PlyRole::kEdgeTo:
      at->edge[role == PlyRole::kEdgeTo] = v;
      break;
    case PlyRole::kSkip:
      break;
  }
  return Status::Ok();
}

bool KeepsNothing(const std::vector<PlyRole>& roles) {
  return std::all_of(roles.begin(), roles.end(), [](PlyRole r) { return r == PlyRole::kSkip; });
}
bool Keeps(const std::vector<PlyRole>& roles, PlyRole role) {
  return std::find(roles.begin(), roles.end(), role) != roles.end();
}

// Every instance of element `e`: what `roles` keeps of it into `out`
// (`vertices` of the vertex element, for checking an edge's ends), the
// rest read and left.
template <typename Source>
Status ReadPlyElement(const PlyElement& e, const std::vector<PlyRole>& roles, const PlyPlan& plan,
                      bool vertex, uint64_t vertices, Source* src, PlyStrands* out) {
  if (e.properties.empty()) return Status::Ok();  // nothing in the body
  // The count the bytes can hold, before sizing anything by it.
  if (const std::string why = PlyCountUnfit(e, *src); !why.empty()) return Bad(why);
  const uint64_t min_bytes = MinPlyInstanceBytes(e, Source::kBinary);
  // An element the reader keeps nothing of, with no lists, in one skip.
  if constexpr (Source::kBinary) {
    if (NoList(e) && KeepsNothing(roles)) {
      src->SkipBytes(e.count * min_bytes);
      return Status::Ok();
    }
  }
  const bool edges = Keeps(roles, PlyRole::kEdgeFrom);
  if (vertex) {
    out->raw.position.reserve(3 * e.count);
    if (plan.color) out->raw.color.reserve(3 * e.count);
    if (plan.thickness) out->raw.thickness.reserve(e.count);
  }
  if (edges) out->edges.reserve(e.count);
  if (!vertex && !edges && !KeepsNothing(roles)) out->raw.points.reserve(e.count);
  for (uint64_t i = 0; i < e.count; ++i) {
    PlyInstance at;
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const PlyProperty& p = e.properties[k];
      auto fail = [&](const std::string& why) {
        return Bad(e.name + " " + Str(i) + " of " + Str(e.count) + ", property " + p.name + ": " +
                   why);
      };
      double v = 0;
      if (!src->Read(p.list ? p.count_type : p.type, &v)) return fail(src->error());
      if (p.list) {
        if (v < 0) return fail("negative list length");
        if (!src->SkipValues(p.type, static_cast<uint64_t>(v))) return fail(src->error());
      } else if (Status s = TakePlyValue(roles[k], p.type, v, i, &at, out); !s.ok()) {
        return s;
      }
    }
    if (vertex) {
      out->raw.position.insert(out->raw.position.end(), at.xyz, at.xyz + 3);
      if (plan.color) out->raw.color.insert(out->raw.color.end(), at.rgb, at.rgb + 3);
      if (plan.thickness) out->raw.thickness.push_back(at.thickness);
    }
    if (edges) {
      for (const double end : at.edge)
        if (end < 0 || end >= static_cast<double>(vertices))
          return Bad(e.name + " " + Str(i) + " joins vertex " +
                     std::to_string(static_cast<int64_t>(end)) + ", outside the " + Str(vertices) +
                     " vertices");
      out->edges.push_back({static_cast<uint32_t>(at.edge[0]), static_cast<uint32_t>(at.edge[1])});
    }
  }
  return Status::Ok();
}

// A strand id that comes back after another one: its vertices are not consecutive.
Status CheckPlyRuns(std::vector<std::pair<int64_t, uint64_t>> runs) {
  std::sort(runs.begin(), runs.end());
  for (size_t i = 1; i < runs.size(); ++i)
    if (runs[i].first == runs[i - 1].first)
      return Bad("strand " + std::to_string(runs[i].first) + " at vertex " +
                 Str(runs[i - 1].second) + " and again at vertex " + Str(runs[i].second) +
                 ": a strand's vertices must be consecutive");
  return Status::Ok();
}

// The strands that `edges` chain the vertices into: each vertex on at
// most two edges (a repeated edge counts once), every chain open, each
// walked from its lower-indexed end (tools write a strand root first); a
// vertex on no edge is a strand of one point (dropped later). Reorders
// raw's per-point arrays into chain order.
Status ChainEdges(const std::vector<std::array<uint32_t, 2>>& edges, RawStrands* raw) {
  constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();
  const size_t nv = raw->position.size() / 3;
  std::vector<std::array<uint32_t, 2>> next(nv, {kNone, kNone});
  auto join = [&](uint32_t a, uint32_t b) {
    std::array<uint32_t, 2>& n = next[a];
    if (n[0] == b || n[1] == b) return true;
    if (n[0] == kNone) return n[0] = b, true;
    if (n[1] == kNone) return n[1] = b, true;
    return false;
  };
  for (size_t i = 0; i < edges.size(); ++i) {
    const auto [a, b] = edges[i];
    if (a == b) return Bad("edge " + Str(i) + " joins vertex " + Str(a) + " to itself");
    const bool a_joined = join(a, b);
    if (!a_joined || !join(b, a))
      return Bad("edge " + Str(i) + " gives vertex " + Str(a_joined ? b : a) +
                 " a third edge: strands from edges must be chains");
  }
  RawStrands out;
  out.default_thickness = raw->default_thickness;
  out.position.reserve(raw->position.size());
  out.color.reserve(raw->color.size());
  out.thickness.reserve(raw->thickness.size());
  std::vector<uint8_t> seen(nv, 0);
  auto take = [&](uint32_t v) {
    seen[v] = 1;
    out.position.insert(out.position.end(), &raw->position[3 * v], &raw->position[3 * v] + 3);
    if (!raw->color.empty())
      out.color.insert(out.color.end(), &raw->color[3 * v], &raw->color[3 * v] + 3);
    if (!raw->thickness.empty()) out.thickness.push_back(raw->thickness[v]);
  };
  for (uint32_t v = 0; v < nv; ++v) {
    if (seen[v] || next[v][1] != kNone) continue;  // a chain starts at an end
    if (out.points.size() == kMaxHairFileStrands)
      return Bad("the edges make more than " + Str(kMaxHairFileStrands) + " strands");
    uint64_t n = 0;
    for (uint32_t prev = kNone, at = v; at != kNone; ++n) {
      take(at);
      const uint32_t to = next[at][0] != prev ? next[at][0] : next[at][1];
      prev = at, at = to;
    }
    out.points.push_back(n);
  }
  for (uint32_t v = 0; v < nv; ++v)
    if (!seen[v])
      return Bad("the edges through vertex " + Str(v) +
                 " close a loop: strands from edges must be open chains");
  *raw = std::move(out);
  return Status::Ok();
}

template <typename Source>
Status ReadPlyBody(const PlyHeader& h, const PlyPlan& plan, Source* src, RawStrands* raw) {
  PlyStrands got;
  const uint64_t vertices = h.elements[plan.vertex].count;
  for (size_t e = 0; e < h.elements.size(); ++e)
    if (Status s = ReadPlyElement(h.elements[e], plan.roles[e], plan, e == plan.vertex, vertices,
                                  src, &got);
        !s.ok())
      return s;
  if (!src->AtEnd()) return Bad(TrailingBytes(src->left(), "the last element of the ply file"));
  switch (plan.source) {
    case StrandSource::kCount: {
      uint64_t sum = 0;
      for (const uint64_t n : got.raw.points) sum += n;  // <= 4e6 * 2^32: no overflow
      if (sum != vertices)
        return Bad("the strands' counts add up to " + Str(sum) +
                   " points, the vertex element has " + Str(vertices));
      break;
    }
    case StrandSource::kId:
      if (Status s = CheckPlyRuns(std::move(got.runs)); !s.ok()) return s;
      break;
    case StrandSource::kEdges:
      if (Status s = ChainEdges(got.edges, &got.raw); !s.ok()) return s;
      break;
  }
  *raw = std::move(got.raw);
  return Status::Ok();
}

}  // namespace

Status ReadPlyStrands(std::string_view bytes, RawStrands* raw) {
  PlyHeader h;
  if (Status s = ParsePlyHeader(bytes, &h); !s.ok()) return HairFileError(s.message());
  PlyPlan plan;
  if (Status s = PlanPly(h, &plan); !s.ok()) return s;
  const std::string_view body = bytes.substr(h.body);
  if (h.binary) {
    PlyBinary src(body);
    return ReadPlyBody(h, plan, &src, raw);
  }
  PlyAscii src(body);
  return ReadPlyBody(h, plan, &src, raw);
}

}  // namespace hairsim
