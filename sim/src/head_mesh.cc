#include "hairsim/sim/head_mesh.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <string>

#include "ply.h"

namespace hairsim {
namespace {

// Padding of the field around the mesh's box: at least four cells, and
// 4 cm, past the widest wisp's section (3 cm) and the contact margin, so
// that every contact is found inside the field.
constexpr int kSdfPaddingCells = 4;
constexpr double kSdfPaddingMetres = 0.04;

Status Bad(const std::string& why) {
  return InvalidArgument("head mesh: " + why);
}

using Triangle = std::array<int, 3>;

// Faces of n >= 3 vertex indices as a fan of triangles.
void AddFan(const std::vector<int>& face, std::vector<Triangle>* out) {
  for (size_t k = 2; k < face.size(); ++k) out->push_back({face[0], face[k - 1], face[k]});
}

// OBJ: `v x y z [w]` and `f a b c ...` with a, b, c as i, i/t, i//n or
// i/t/n, 1-based or negative (from the last vertex read); the rest skipped.
Status ReadObj(std::string_view bytes, std::vector<Vec3>* v, std::vector<Triangle>* t) {
  std::vector<int> face;
  size_t pos = 0;
  for (int line_no = 1; pos < bytes.size(); ++line_no) {
    size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) eol = bytes.size();
    std::string_view line = bytes.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const std::vector<std::string_view> w = SplitWords(line);
    pos = eol + 1;
    if (w.empty() || w[0][0] == '#') continue;
    const std::string where = "obj line " + std::to_string(line_no) + ": ";
    if (w[0] == "v") {
      if (w.size() < 4) return Bad(where + "a vertex needs x y z");
      double xyz[3];
      for (int k = 0; k < 3; ++k) {
        const auto r = std::from_chars(w[k + 1].data(), w[k + 1].data() + w[k + 1].size(), xyz[k]);
        if (r.ec != std::errc() || r.ptr != w[k + 1].data() + w[k + 1].size())
          return Bad(where + std::string("'").append(w[k + 1]).append("' is not a number"));
      }
      if (v->size() == kMaxHeadMeshVertices)
        return Bad(where + "more than " + std::to_string(kMaxHeadMeshVertices) + " vertices");
      v->emplace_back(xyz[0], xyz[1], xyz[2]);
    } else if (w[0] == "f") {
      if (w.size() < 4) return Bad(where + "a face needs at least three vertices");
      face.clear();
      for (size_t k = 1; k < w.size(); ++k) {
        const std::string_view ref = w[k].substr(0, w[k].find('/'));
        long long i = 0;
        const auto r = std::from_chars(ref.data(), ref.data() + ref.size(), i);
        if (r.ec != std::errc() || r.ptr != ref.data() + ref.size() || i == 0)
          return Bad(where + std::string("'").append(w[k]).append("' is not a vertex index"));
        const long long index = i > 0 ? i - 1 : static_cast<long long>(v->size()) + i;
        if (index < 0 || index >= static_cast<long long>(v->size()))
          return Bad(where + "vertex " + std::to_string(i) + " is not among the " +
                     std::to_string(v->size()) + " read so far");
        face.push_back(static_cast<int>(index));
      }
      if (t->size() + face.size() - 2 > kMaxHeadMeshTriangles)
        return Bad(where + "more than " + std::to_string(kMaxHeadMeshTriangles) + " triangles");
      AddFan(face, t);
    }
  }
  return Status::Ok();
}

// PLY: the vertex element's x, y, z and the face element's index list.
template <typename Source>
Status ReadPlyBody(const PlyHeader& h, Source* src, std::vector<Vec3>* v,
                   std::vector<Triangle>* t) {
  std::vector<int> face;
  for (const PlyElement& e : h.elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    if (e.properties.empty()) continue;
    if (const std::string why = PlyCountUnfit(e, *src); !why.empty()) return Bad(why);
    if (is_vertex && e.count > kMaxHeadMeshVertices)
      return Bad("ply: more than " + std::to_string(kMaxHeadMeshVertices) + " vertices");
    if (is_vertex) v->reserve(e.count);
    for (uint64_t i = 0; i < e.count; ++i) {
      double xyz[3] = {0, 0, 0};
      for (const PlyProperty& p : e.properties) {
        auto fail = [&](const std::string& why) {
          return Bad("ply: " + e.name + " " + std::to_string(i) + ", property " + p.name + ": " +
                     why);
        };
        double value = 0;
        if (!src->Read(p.list ? p.count_type : p.type, &value)) return fail(src->error());
        if (!p.list) {
          const int axis = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
          if (is_vertex && axis >= 0) xyz[axis] = value;
          continue;
        }
        if (value < 0) return fail("negative list length");
        const auto n = static_cast<uint64_t>(value);
        if (!is_face || (p.name != "vertex_indices" && p.name != "vertex_index")) {
          if (!src->SkipValues(p.type, n)) return fail(src->error());
          continue;
        }
        if (n < 3 || n > 1024) return fail("a face of " + std::to_string(n) + " vertices");
        if (!PlyIsInt(p.type)) return fail("indices must be an int type");
        face.clear();
        for (uint64_t k = 0; k < n; ++k) {
          double index = 0;
          if (!src->Read(p.type, &index)) return fail(src->error());
          if (index < 0 || index >= static_cast<double>(v->size()))
            return fail("vertex index " + std::to_string(static_cast<int64_t>(index)) +
                        " is not among the " + std::to_string(v->size()) + " vertices");
          face.push_back(static_cast<int>(index));
        }
        if (t->size() + n - 2 > kMaxHeadMeshTriangles)
          return fail("more than " + std::to_string(kMaxHeadMeshTriangles) + " triangles");
        AddFan(face, t);
      }
      if (is_vertex) v->emplace_back(xyz[0], xyz[1], xyz[2]);
    }
  }
  return Status::Ok();
}

Status ReadPly(std::string_view bytes, std::vector<Vec3>* v, std::vector<Triangle>* t) {
  PlyHeader h;
  if (Status s = ParsePlyHeader(bytes, &h); !s.ok()) return Bad(s.message());
  bool has_vertex = false, has_face = false;
  for (const PlyElement& e : h.elements) {
    has_vertex |= e.name == "vertex";
    has_face |= e.name == "face";
  }
  if (!has_vertex || !has_face) return Bad("ply: needs a vertex and a face element");
  const std::string_view body = bytes.substr(h.body);
  if (h.binary) {
    PlyBinary src(body);
    return ReadPlyBody(h, &src, v, t);
  }
  PlyAscii src(body);
  return ReadPlyBody(h, &src, v, t);
}

// The distance from p to triangle (a, b, c) (Ericson, Real-Time Collision
// Detection 5.1.5: the closest point by the Voronoi region p lies in).
double PointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// The samples of triangle t's box, widened by two cells and clamped to the
// field, in [a, b] (inclusive) on each axis: where NearTriangles measures
// exact distances.
void TriangleBox(const HeadMesh& m, int t, int a[3], int b[3]) {
  Vec3 lo = m.vertices[m.triangles[t][0]], hi = lo;
  for (int v : m.triangles[t]) lo = lo.cwiseMin(m.vertices[v]), hi = hi.cwiseMax(m.vertices[v]);
  for (int x = 0; x < 3; ++x) {
    a[x] = std::clamp(static_cast<int>(std::floor((lo[x] - m.origin[x]) / m.cell)) - 2, 0,
                      m.size[x] - 1);
    b[x] = std::clamp(static_cast<int>(std::ceil((hi[x] - m.origin[x]) / m.cell)) + 2, 0,
                      m.size[x] - 1);
  }
}

// Samples NearTriangles visits: the sum of the triangles' boxes.
uint64_t NearTrianglesWork(const HeadMesh& m) {
  uint64_t work = 0;
  for (int t = 0; t < static_cast<int>(m.triangles.size()); ++t) {
    int a[3], b[3];
    TriangleBox(m, t, a, b);
    work += uint64_t(b[0] - a[0] + 1) * (b[1] - a[1] + 1) * (b[2] - a[2] + 1);
  }
  return work;
}

// The field's builder (Bridson's level-set construction, as SDFGen):
// exact distances near each triangle, swept out to the rest through each
// sample's closest triangle, signs from rays' crossings (Signs).
class FieldBuilder {
 public:
  explicit FieldBuilder(HeadMesh* m) : m_(*m), n_(m->size) {
    const size_t cells = static_cast<size_t>(n_[0]) * n_[1] * n_[2];
    m_.distance.assign(cells, std::numeric_limits<float>::max());
    closest_.assign(cells, -1);
  }
  void Build() {
    NearTriangles();
    for (int d = 0; d < 8; ++d) Sweep(d & 1 ? -1 : 1, d & 2 ? -1 : 1, d & 4 ? -1 : 1);
    Signs();
  }

 private:
  size_t Index(int i, int j, int k) const {
    return (static_cast<size_t>(k) * n_[1] + j) * n_[0] + i;
  }
  Vec3 Sample(int i, int j, int k) const { return m_.origin + m_.cell * Vec3(i, j, k); }
  double ToTriangle(const Vec3& p, int t) const {
    const Triangle& tri = m_.triangles[t];
    return PointTriangleDistance(p, m_.vertices[tri[0]], m_.vertices[tri[1]], m_.vertices[tri[2]]);
  }
  void Offer(int i, int j, int k, int t) {
    const size_t c = Index(i, j, k);
    const double d = ToTriangle(Sample(i, j, k), t);
    if (d < m_.distance[c]) m_.distance[c] = static_cast<float>(d), closest_[c] = t;
  }
  // Exact distances within two cells of each triangle's box.
  void NearTriangles() {
    for (int t = 0; t < static_cast<int>(m_.triangles.size()); ++t) {
      int a[3], b[3];
      TriangleBox(m_, t, a, b);
      for (int k = a[2]; k <= b[2]; ++k)
        for (int j = a[1]; j <= b[1]; ++j)
          for (int i = a[0]; i <= b[0]; ++i) Offer(i, j, k, t);
    }
  }
  // One sweep in direction (di, dj, dk): each sample tries the closest
  // triangles of its three neighbours behind it along the axes (the eight
  // sweeps carry each triangle to the samples it is closest to; seven
  // neighbours and two passes, as SDFGen, kept head_mesh_test's errors
  // within the same bounds at 4x the cost: 780 against 186 ms for a
  // 5,000-triangle head).
  void Sweep(int di, int dj, int dk) {
    auto range = [](int n, int d, int* begin, int* end) {
      *begin = d > 0 ? 1 : n - 2;
      *end = d > 0 ? n : -1;
    };
    int i0, i1, j0, j1, k0, k1;
    range(n_[0], di, &i0, &i1);
    range(n_[1], dj, &j0, &j1);
    range(n_[2], dk, &k0, &k1);
    for (int k = k0; k != k1; k += dk)
      for (int j = j0; j != j1; j += dj)
        for (int i = i0; i != i1; i += di)
          for (const int t : {closest_[Index(i - di, j, k)], closest_[Index(i, j - dj, k)],
                              closest_[Index(i, j, k - dk)]})
            if (t >= 0 && t != closest_[Index(i, j, k)]) Offer(i, j, k, t);
  }
  // Signs by vote (a capture's mesh is often open, at the neck or an
  // oblique cut, and a ray through the opening miscounts): along each
  // axis, each row's crossings before a sample and after it are two
  // votes, odd for inside; a sample is inside on four votes of six. A
  // closed mesh's six agree. Rows are moved off the lattice by tiny odd
  // offsets, so that none runs exactly through an edge or a vertex.
  void Signs() {
    std::vector<uint8_t> votes(m_.distance.size(), 0);
    std::vector<int> crossings(m_.distance.size());
    for (int axis = 0; axis < 3; ++axis) {
      std::fill(crossings.begin(), crossings.end(), 0);
      Cross(axis, &crossings);
      const int b = (axis + 1) % 3, c = (axis + 2) % 3;
      int at[3];
      for (at[c] = 0; at[c] < n_[c]; ++at[c])
        for (at[b] = 0; at[b] < n_[b]; ++at[b]) {
          int total = 0;
          for (at[axis] = 0; at[axis] < n_[axis]; ++at[axis])
            total += crossings[Index(at[0], at[1], at[2])];
          int before = 0;
          for (at[axis] = 0; at[axis] < n_[axis]; ++at[axis]) {
            const size_t i = Index(at[0], at[1], at[2]);
            before += crossings[i];
            votes[i] += (before % 2 == 1) + ((total - before) % 2 == 1);
          }
        }
    }
    for (size_t i = 0; i < votes.size(); ++i)
      if (votes[i] >= 4) m_.distance[i] *= -1.0f;
  }
  // Each triangle's crossing of the rows along `axis`, counted at the
  // first sample past it.
  void Cross(int axis, std::vector<int>* crossings) const {
    const int b = (axis + 1) % 3, c = (axis + 2) % 3;
    const double eb = 1.234567e-7 * m_.cell, ec = 2.345678e-7 * m_.cell;
    for (const Triangle& tri : m_.triangles) {
      const Vec3 &p0 = m_.vertices[tri[0]], &p1 = m_.vertices[tri[1]], &p2 = m_.vertices[tri[2]];
      const double blo = std::min({p0[b], p1[b], p2[b]}), bhi = std::max({p0[b], p1[b], p2[b]});
      const double clo = std::min({p0[c], p1[c], p2[c]}), chi = std::max({p0[c], p1[c], p2[c]});
      const int j0 = std::max(0, static_cast<int>(std::ceil((blo - m_.origin[b] - eb) / m_.cell)));
      const int j1 =
          std::min(n_[b] - 1, static_cast<int>(std::floor((bhi - m_.origin[b] - eb) / m_.cell)));
      const int k0 = std::max(0, static_cast<int>(std::ceil((clo - m_.origin[c] - ec) / m_.cell)));
      const int k1 =
          std::min(n_[c] - 1, static_cast<int>(std::floor((chi - m_.origin[c] - ec) / m_.cell)));
      for (int k = k0; k <= k1; ++k)
        for (int j = j0; j <= j1; ++j) {
          const double y = m_.origin[b] + j * m_.cell + eb, z = m_.origin[c] + k * m_.cell + ec;
          // Barycentric weights of (y, z) in the triangle's projection.
          auto edge = [&](const Vec3& p, const Vec3& q) {
            return (q[b] - p[b]) * (z - p[c]) - (q[c] - p[c]) * (y - p[b]);
          };
          const double wa = edge(p1, p2), wb = edge(p2, p0), wc = edge(p0, p1);
          if (!((wa > 0 && wb > 0 && wc > 0) || (wa < 0 && wb < 0 && wc < 0))) continue;
          const double x = (wa * p0[axis] + wb * p1[axis] + wc * p2[axis]) / (wa + wb + wc);
          const int i = static_cast<int>(std::ceil((x - m_.origin[axis]) / m_.cell));
          if (i >= n_[axis]) continue;
          int at[3];
          at[axis] = std::max(i, 0), at[b] = j, at[c] = k;
          ++(*crossings)[Index(at[0], at[1], at[2])];
        }
    }
  }

  HeadMesh& m_;
  const std::array<int, 3> n_;
  std::vector<int> closest_;  // per sample: the triangle its distance is to (-1: none yet)
};

}  // namespace

Vec3 HeadMesh::Min() const {
  Vec3 lo = vertices.front();
  for (const Vec3& v : vertices) lo = lo.cwiseMin(v);
  return lo;
}
Vec3 HeadMesh::Max() const {
  Vec3 hi = vertices.front();
  for (const Vec3& v : vertices) hi = hi.cwiseMax(v);
  return hi;
}

double HeadMesh::Distance(const Vec3& q, Vec3* normal) const {
  const Vec3 g = (q - origin) / cell;  // in samples
  Vec3 c;
  int i0[3];
  double f[3];
  for (int x = 0; x < 3; ++x) {
    c[x] = std::clamp(g[x], 0.0, static_cast<double>(size[x] - 1));
    i0[x] = std::min(static_cast<int>(c[x]), size[x] - 2);
    f[x] = c[x] - i0[x];
  }
  auto at = [&](int di, int dj, int dk) {
    return static_cast<double>(
        distance[(static_cast<size_t>(i0[2] + dk) * size[1] + (i0[1] + dj)) * size[0] + i0[0] +
                 di]);
  };
  double v[2][2][2];
  for (int dk = 0; dk < 2; ++dk)
    for (int dj = 0; dj < 2; ++dj)
      for (int di = 0; di < 2; ++di) v[dk][dj][di] = at(di, dj, dk);
  auto lerp = [](double a, double b, double t) { return a + t * (b - a); };
  // Along x, then y, then z; the partial derivatives from the same weights.
  double x00 = lerp(v[0][0][0], v[0][0][1], f[0]), x10 = lerp(v[0][1][0], v[0][1][1], f[0]);
  double x01 = lerp(v[1][0][0], v[1][0][1], f[0]), x11 = lerp(v[1][1][0], v[1][1][1], f[0]);
  const double y0 = lerp(x00, x10, f[1]), y1 = lerp(x01, x11, f[1]);
  const double d = lerp(y0, y1, f[2]);
  const Vec3 grad(lerp(lerp(v[0][0][1] - v[0][0][0], v[0][1][1] - v[0][1][0], f[1]),
                       lerp(v[1][0][1] - v[1][0][0], v[1][1][1] - v[1][1][0], f[1]), f[2]),
                  lerp(x10 - x00, x11 - x01, f[2]), y1 - y0);
  const double len = grad.norm();
  *normal = len > 1e-12 ? Vec3(grad / len) : Vec3::UnitY();
  if (g == c) return d;
  // Outside the field (over 4 cm from the mesh's box): the larger of two
  // lower bounds on the distance, to the box of the mesh and the field's
  // value less the way to it; the first is exact far off.
  const Vec3 lo = origin + Vec3::Constant(pad * cell);
  const Vec3 hi = origin + cell * Vec3(size[0] - 1 - pad, size[1] - 1 - pad, size[2] - 1 - pad);
  const Vec3 to_box = (q - q.cwiseMax(lo).cwiseMin(hi));
  return std::max(to_box.norm(), d - cell * (g - c).norm());
}

Status BuildHeadField(HeadMesh* m) {
  if (m->vertices.size() < 4 || m->triangles.size() < 4)
    return Bad("needs at least 4 vertices and 4 triangles, has " +
               std::to_string(m->vertices.size()) + " and " + std::to_string(m->triangles.size()));
  if (m->vertices.size() > kMaxHeadMeshVertices || m->triangles.size() > kMaxHeadMeshTriangles)
    return Bad("more than " + std::to_string(kMaxHeadMeshTriangles) + " triangles or vertices");
  for (size_t i = 0; i < m->vertices.size(); ++i)
    if (!m->vertices[i].allFinite() || m->vertices[i].cwiseAbs().maxCoeff() > 2.0)
      return Bad("vertex " + std::to_string(i) +
                 " is not finite within 2 m of the origin (check the scale)");
  for (size_t t = 0; t < m->triangles.size(); ++t)
    for (int v : m->triangles[t])
      if (v < 0 || v >= static_cast<int>(m->vertices.size()))
        return Bad("triangle " + std::to_string(t) + " has vertex " + std::to_string(v) + " of " +
                   std::to_string(m->vertices.size()));
  const Vec3 lo = m->Min(), hi = m->Max();
  const double longest = (hi - lo).maxCoeff();
  if (!(longest >= 0.02))
    return Bad("the mesh spans " + std::to_string(longest) + " m, under a head's 2 cm");
  m->normals.assign(m->vertices.size(), Vec3::Zero());
  for (const Triangle& t : m->triangles) {
    const Vec3 n =
        (m->vertices[t[1]] - m->vertices[t[0]]).cross(m->vertices[t[2]] - m->vertices[t[0]]);
    for (int v : t) m->normals[v] += n;  // |n| is twice the area: area-weighted
  }
  for (Vec3& n : m->normals) n = n.norm() > 0.0 ? Vec3(n.normalized()) : Vec3::UnitY();
  // At least 1 mm a cell, so the 4 cm padding of a small mesh stays at
  // most 40 cells a side (the field at most 144^3 samples).
  m->cell = std::max(longest / (kHeadSdfResolution - 1), 0.001);
  const int pad =
      std::max(kSdfPaddingCells, static_cast<int>(std::ceil(kSdfPaddingMetres / m->cell)));
  m->origin = lo - Vec3::Constant(pad * m->cell);
  for (int x = 0; x < 3; ++x)
    m->size[x] = static_cast<int>(std::ceil((hi[x] - lo[x]) / m->cell)) + 1 + 2 * pad;
  m->pad = pad;
  if (const uint64_t work = NearTrianglesWork(*m); work > kMaxHeadFieldWork)
    return {StatusCode::kResourceExhausted,
            "head mesh: the triangles' boxes cover " + std::to_string(work) +
                " field samples in all, more than " + std::to_string(kMaxHeadFieldWork) +
                " (a mesh of many large or overlapping triangles; give its surface as "
                "smaller triangles that do not cross the head)"};
  FieldBuilder(m).Build();
  return Status::Ok();
}

namespace {

// A head mesh may carry its neck and a bust below: what lies within this
// of its top is the head (a head is 22-25 cm chin to crown), m.
constexpr double kHeadHeight = 0.25;

// The box of the vertices within kHeadHeight of the top.
void HeadBox(const std::vector<Vec3>& v, Vec3* lo, Vec3* hi) {
  double top = -std::numeric_limits<double>::max();
  for (const Vec3& p : v) top = std::max(top, p.y());
  *lo = Vec3::Constant(std::numeric_limits<double>::max()), *hi = -*lo;
  for (const Vec3& p : v)
    if (p.y() >= top - kHeadHeight) *lo = lo->cwiseMin(p), *hi = hi->cwiseMax(p);
}

// Quarter turns about +Y that put the neck behind the head (-Z): the
// lowest 15% of the mesh's height is its neck, and a neck stands behind
// the head's middle (the face and nose before it). 0 where the neck is
// within 3% of the head's width of the middle (nothing to tell by).
int FacingTurns(const std::vector<Vec3>& v) {
  Vec3 lo = v.front(), hi = lo;
  for (const Vec3& p : v) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double cut = lo.y() + 0.15 * (hi.y() - lo.y());
  Vec3 neck = Vec3::Zero();
  int n = 0;
  for (const Vec3& p : v)
    if (p.y() <= cut) neck += p, ++n;
  const Vec3 back = neck / std::max(n, 1) - 0.5 * (lo + hi);
  const Eigen::Vector2d flat(back.x(), back.z());
  if (n == 0 || flat.norm() < 0.03 * std::max(hi.x() - lo.x(), hi.z() - lo.z())) return 0;
  // A turn takes (x, z) to (z, -x): the neck's z after k turns.
  const double z_after[4] = {flat.y(), -flat.x(), -flat.y(), flat.x()};
  return static_cast<int>(std::min_element(z_after, z_after + 4) - z_after);
}

Status ReadMeshFile(MeshFormat format, std::string_view bytes, HeadMesh* m) {
  if (Status s = format == MeshFormat::kObj ? ReadObj(bytes, &m->vertices, &m->triangles)
                                            : ReadPly(bytes, &m->vertices, &m->triangles);
      !s.ok())
    return s;
  if (m->vertices.empty()) return Bad("no vertices");
  for (const Vec3& v : m->vertices)
    if (!v.allFinite()) return Bad("a vertex is not finite");
  return Status::Ok();
}

}  // namespace

Status ReadHeadMesh(MeshFormat format, std::string_view bytes, const FileFrame& frame,
                    HeadMesh* out) {
  if (!(frame.scale >= 0.0 && frame.scale <= 1000.0))
    return Bad("scale must be in [0, 1000] m per unit");
  HeadMesh m;
  if (Status s = ReadMeshFile(format, bytes, &m); !s.ok()) return s;
  FileFrame f = frame;
  if (f.scale == 0.0) f.scale = GuessMetresPerUnit((m.Max() - m.Min()).maxCoeff());
  if (f.up == UpAxis::kAuto) f.up = UpAxis::kY;
  for (Vec3& v : m.vertices) v = f.Apply(v);
  if (Status s = BuildHeadField(&m); !s.ok()) return s;
  *out = std::move(m);
  return Status::Ok();
}

Status PlaceHeadMesh(MeshFormat format, std::string_view bytes, FileFrame* frame, HeadMesh* out) {
  if (!(frame->scale > 0.0 && frame->scale <= 1000.0) || frame->up == UpAxis::kAuto)
    return Bad("placing a mesh needs its scale and up axis");
  HeadMesh m;
  if (Status s = ReadMeshFile(format, bytes, &m); !s.ok()) return s;
  const std::vector<Vec3> file = m.vertices;
  FileFrame f = *frame;
  f.turns = 0, f.offset = Vec3::Zero();
  for (Vec3& v : m.vertices) v = f.Apply(v);
  f.turns = FacingTurns(m.vertices);
  for (size_t k = 0; k < file.size(); ++k) m.vertices[k] = f.Apply(file[k]);
  Vec3 lo, hi;
  HeadBox(m.vertices, &lo, &hi);
  f.offset = BodyDef{}.head_center - 0.5 * (lo + hi);
  for (Vec3& v : m.vertices) v += f.offset;
  if (Status s = BuildHeadField(&m); !s.ok()) return s;
  *frame = f;
  *out = std::move(m);
  return Status::Ok();
}

BodyDef BodyForHeadMesh(std::shared_ptr<const HeadMesh> mesh) {
  const BodyDef ref;
  BodyDef b;
  Vec3 lo, hi;
  HeadBox(mesh->vertices, &lo, &hi);
  b.head_center = 0.5 * (lo + hi);
  b.head_radii = (0.5 * (hi - lo)).cwiseMax(Vec3::Constant(0.01));
  PlaceNeckAndShoulders(b.head_center, b.head_radii.cwiseQuotient(ref.head_radii).mean(), &b);
  b.head_mesh = std::move(mesh);
  return b;
}

}  // namespace hairsim
