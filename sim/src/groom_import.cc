#include "hairsim/sim/groom_import.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "hairsim/sim/groom.h"
#include "hairsim/sim/material.h"
#include "skeleton.h"
#include "sphere_fit.h"

namespace hairsim {
namespace {

// The strands kept, in the head frame: strand s's points are
// point[first[s], first[s + 1]), its arc length at each in `arc`.
struct Polylines {
  std::vector<Vec3> point;
  std::vector<double> arc;       // per point: the length from the root, m
  std::vector<size_t> first{0};  // per strand, and one past the last
  std::vector<int> source;       // per strand: its index in the StrandSet
  int Count() const { return static_cast<int>(source.size()); }
  const Vec3& Root(int s) const { return point[first[s]]; }
  double Length(int s) const { return arc[first[s + 1] - 1]; }
  // The point at arc length `at` (clamped to the strand).
  Vec3 At(int s, double at) const {
    const size_t b = first[s], e = first[s + 1];
    const size_t k = std::upper_bound(arc.begin() + b, arc.begin() + e, at) - arc.begin();
    if (k >= e) return point[e - 1];
    if (k == b) return point[b];
    const double f = (at - arc[k - 1]) / (arc[k] - arc[k - 1]);
    return point[k - 1] + f * (point[k] - point[k - 1]);
  }
};

// Closer than this, two consecutive points are one (a zero-length segment), m.
constexpr double kSamePoint = 1e-7;

// The strands mapped by `frame`, consecutive repeated points merged; a
// strand left with one point is counted in *zero_length.
Polylines MapStrands(const StrandSet& in, const FileFrame& frame, int* zero_length) {
  Polylines p;
  p.point.reserve(in.PointCount());
  p.arc.reserve(in.PointCount());
  size_t first = 0;
  for (int s = 0; s < in.StrandCount(); first += in.points_per_strand[s], ++s) {
    const size_t begin = p.point.size();
    for (int k = 0; k < in.points_per_strand[s]; ++k) {
      const float* q = &in.position[3 * (first + k)];
      const Vec3 v = frame.Apply(Vec3(q[0], q[1], q[2]));
      const double d = p.point.size() > begin ? (v - p.point.back()).norm() : 0.0;
      if (p.point.size() > begin && d < kSamePoint) continue;
      p.arc.push_back(p.point.size() > begin ? p.arc.back() + d : 0.0);
      p.point.push_back(v);
    }
    if (p.point.size() - begin < 2) {
      p.point.resize(begin), p.arc.resize(begin);
      ++*zero_length;
      continue;
    }
    p.first.push_back(p.point.size());
    p.source.push_back(s);
  }
  return p;
}

// The strands of `p` that `keep` says, in order.
Polylines Keep(const Polylines& p, const std::vector<bool>& keep) {
  Polylines out;
  for (int s = 0; s < p.Count(); ++s) {
    if (!keep[s]) continue;
    out.point.insert(out.point.end(), p.point.begin() + p.first[s],
                     p.point.begin() + p.first[s + 1]);
    out.arc.insert(out.arc.end(), p.arc.begin() + p.first[s], p.arc.begin() + p.first[s + 1]);
    out.first.push_back(out.point.size());
    out.source.push_back(p.source[s]);
  }
  return out;
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Outliers (decision): a strand whose root lies over four times the
// roots' median distance from their median point, plus 5 cm, away from
// it, or any of whose points lies over 3 m from it (a stray strand of a
// capture, or one a tool left at the origin). False where none is.
std::vector<bool> NotOutliers(const Polylines& p, int* outliers) {
  Vec3 median;
  std::vector<double> v(p.Count());
  for (int a = 0; a < 3; ++a) {
    for (int s = 0; s < p.Count(); ++s) v[s] = p.Root(s)[a];
    median[a] = Median(v);
  }
  for (int s = 0; s < p.Count(); ++s) v[s] = (p.Root(s) - median).norm();
  const double reach = 4.0 * Median(v) + 0.05;
  std::vector<bool> keep(p.Count(), true);
  for (int s = 0; s < p.Count(); ++s) {
    keep[s] = v[s] <= reach;
    for (size_t k = p.first[s]; k < p.first[s + 1] && keep[s]; ++k)
      keep[s] = (p.point[k] - median).norm() <= 3.0;
    *outliers += !keep[s];
  }
  return keep;
}

// A fibre's radius (m) and where it came from: half the file's thickness
// scaled to metres (the median over its points, or the header's default)
// where that is a human hair's, 5 to 150 um; else the material's default.
double FibreRadius(const StrandSet& in, double scale, std::string* from) {
  const double fallback = MaterialDef{}.strand_radius;
  double thickness = in.default_thickness;
  if (!in.thickness.empty()) {
    std::vector<double> t;
    const size_t stride = std::max<size_t>(1, in.thickness.size() / 100'000);
    for (size_t k = 0; k < in.thickness.size(); k += stride) t.push_back(in.thickness[k]);
    thickness = Median(t);
  }
  const auto um = [](double m) { return std::to_string(static_cast<int>(std::lround(m * 1e6))); };
  if (!(thickness > 0.0)) {
    *from = "the file gives no thickness: the default " + um(fallback) + " um";
    return fallback;
  }
  const double r = 0.5 * thickness * scale;
  if (r >= 5e-6 && r <= 150e-6) {
    *from = "half the file's thickness, " + um(r) + " um";
    return r;
  }
  *from = "the file's thickness " + std::to_string(thickness) + " is " +
          std::to_string(2.0 * r * 1e3) + " mm after scaling, not a hair's: the default " +
          um(fallback) + " um";
  return fallback;
}

// Splits strands [begin, end) of `order` into groups of `per` (the last
// ones a strand short where the count does not divide), by medians along
// the widest axis of the strands' features: balanced groups of strands
// that grow and run close together. Appends each group's end to `ends`.
void Split(const std::vector<Eigen::Matrix<double, 6, 1>>& feature, std::vector<int>* order,
           int begin, int end, int groups, std::vector<int>* ends) {
  if (groups <= 1) {
    ends->push_back(end);
    return;
  }
  Eigen::Matrix<double, 6, 1> lo = feature[(*order)[begin]], hi = lo;
  for (int k = begin; k < end; ++k) {
    lo = lo.cwiseMin(feature[(*order)[k]]);
    hi = hi.cwiseMax(feature[(*order)[k]]);
  }
  int axis;
  (hi - lo).maxCoeff(&axis);
  const int left_groups = groups / 2;
  // Strands to the left in proportion to its groups (sizes stay within one).
  const int mid =
      begin + static_cast<int>(static_cast<int64_t>(end - begin) * left_groups / groups);
  std::nth_element(order->begin() + begin, order->begin() + mid, order->begin() + end,
                   [&](int a, int b) {
                     const double fa = feature[a][axis], fb = feature[b][axis];
                     return fa != fb ? fa < fb : a < b;  // ties by index: deterministic
                   });
  Split(feature, order, begin, mid, left_groups, ends);
  Split(feature, order, mid, end, groups - left_groups, ends);
}

// Lloyd iterations of a k-means over the features from the median splits'
// groups, each cluster holding at most `per` strands: every strand, in
// order of its distance to its kNearest nearest centroids, joins the
// nearest with room (the splits cut through wisps that lie side by side;
// this gathers each wisp's strands). Rewrites order and ends as groups.
// Skipped past kMaxWork strand-centroid distances an iteration.
void Refine(const std::vector<Eigen::Matrix<double, 6, 1>>& feature, int per,
            std::vector<int>* order, std::vector<int>* ends) {
  constexpr int kIterations = 6, kNearest = 8;
  constexpr int64_t kMaxWork = 200'000'000;
  const int strands = static_cast<int>(feature.size()), wisps = static_cast<int>(ends->size());
  if (static_cast<int64_t>(strands) * wisps > kMaxWork || wisps < 2) return;
  std::vector<int> cluster(strands);
  for (int w = 0, begin = 0; w < wisps; begin = (*ends)[w], ++w)
    for (int k = begin; k < (*ends)[w]; ++k) cluster[(*order)[k]] = w;
  const int near = std::min(kNearest, wisps);
  struct Candidate {
    double d;
    int strand, wisp;
  };
  std::vector<Eigen::Matrix<double, 6, 1>> centroid(wisps);
  std::vector<int> size(wisps);
  std::vector<Candidate> candidates;
  std::vector<std::pair<double, int>> dist(wisps);
  for (int it = 0; it < kIterations; ++it) {
    for (auto& c : centroid) c.setZero();
    std::fill(size.begin(), size.end(), 0);
    for (int s = 0; s < strands; ++s) centroid[cluster[s]] += feature[s], ++size[cluster[s]];
    for (int w = 0; w < wisps; ++w)
      if (size[w] > 0) centroid[w] /= size[w];
    candidates.clear();
    for (int s = 0; s < strands; ++s) {
      for (int w = 0; w < wisps; ++w) dist[w] = {(feature[s] - centroid[w]).squaredNorm(), w};
      std::partial_sort(dist.begin(), dist.begin() + near, dist.end());
      for (int k = 0; k < near; ++k) candidates.push_back({dist[k].first, s, dist[k].second});
    }
    std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
      return a.d != b.d ? a.d < b.d : a.strand != b.strand ? a.strand < b.strand : a.wisp < b.wisp;
    });
    std::vector<int> next(strands, -1);
    std::fill(size.begin(), size.end(), 0);
    for (const Candidate& c : candidates)
      if (next[c.strand] < 0 && size[c.wisp] < per) next[c.strand] = c.wisp, ++size[c.wisp];
    for (int s = 0; s < strands; ++s) {  // none of its nearest had room: the nearest that has
      if (next[s] >= 0) continue;
      int best = -1;
      for (int w = 0; w < wisps; ++w)
        if (size[w] < per && (best < 0 || (feature[s] - centroid[w]).squaredNorm() <
                                              (feature[s] - centroid[best]).squaredNorm()))
          best = w;
      next[s] = best, ++size[best];
    }
    cluster.swap(next);
  }
  // Groups in cluster order, strands in index order within each.
  std::vector<int> by(strands);
  std::iota(by.begin(), by.end(), 0);
  std::stable_sort(by.begin(), by.end(), [&](int a, int b) { return cluster[a] < cluster[b]; });
  *order = by;
  ends->assign(wisps, 0);
  for (int s : by) ++(*ends)[cluster[s]];
  for (int w = 1; w < wisps; ++w) (*ends)[w] += (*ends)[w - 1];
}

// The mean of a strand's point colours, in [0, 1], or brown where the file
// has none (or none that is finite).
Vec3 StrandColor(const StrandSet& in, int strand, size_t first) {
  const Vec3 brown = GroomDef{}.color;
  if (in.color.empty()) return brown;
  Vec3 sum = Vec3::Zero();
  const int n = in.points_per_strand[strand];
  for (int k = 0; k < n; ++k)
    for (int c = 0; c < 3; ++c) sum[c] += in.color[3 * (first + k) + c];
  const Vec3 mean = sum / n;
  return mean.allFinite() ? mean.cwiseMax(0.0).cwiseMin(1.0) : brown;
}

// The largest scale of the default head's proportions, at most `scale`,
// about `center`, that leaves every hair point past the first 2 cm of its
// strand `lift` m or more outside (a point's distance from the ellipsoid
// taken as its radial one, exact on a sphere; the hair in between rests
// on the head as it was captured).
double ClearScale(const Polylines& p, const Vec3& center, double scale, double lift) {
  const BodyDef ref;
  const double lift_units = lift / ref.head_radii.minCoeff();
  const size_t stride = std::max<size_t>(1, p.point.size() / 200'000);
  for (size_t k = 0; k < p.point.size(); k += stride)
    if (p.arc[k] >= 0.02)
      scale =
          std::min(scale, (p.point[k] - center).cwiseQuotient(ref.head_radii).norm() - lift_units);
  return scale;
}

// The sphere of radius r nearest to points q (least squares of
// |q_i - c| - r), from a start below their mean (+Y up: roots lie over the
// head). Gauss-Newton, each step at most half the radius, so that a poorly
// pinned direction does not throw the centre across the hair.
SphereFit FitSphereOfRadius(const std::vector<Vec3>& q, double r) {
  SphereFit f;
  f.radius = r;
  if (q.empty()) return f;
  Vec3 c = Vec3::Zero();
  for (const Vec3& v : q) c += v;
  c = c / static_cast<double>(q.size()) - r * Vec3::UnitY();
  for (int it = 0; it < 100; ++it) {
    Mat3 jtj = Mat3::Zero();
    Vec3 jtr = Vec3::Zero();
    for (const Vec3& v : q) {
      const Vec3 d = v - c;
      const double len = d.norm();
      if (len < 1e-12) continue;
      const Vec3 j = -d / len;  // d(|q - c| - r)/dc
      jtj += j * j.transpose();
      jtr += j * (len - r);
    }
    jtj += 1e-9 * (jtj.trace() + 1.0) * Mat3::Identity();
    Vec3 step = -jtj.ldlt().solve(jtr);
    if (!step.allFinite()) return f;
    if (step.norm() > 0.5 * r) step *= 0.5 * r / step.norm();
    c += step;
    if (step.norm() < 1e-9 * r) break;
  }
  double sum = 0.0;
  for (const Vec3& v : q) sum += std::pow((v - c).norm() - r, 2);
  f.center = c;
  f.rms = std::sqrt(sum / q.size());
  f.ok = c.allFinite() && std::isfinite(f.rms);
  return f;
}

// The head the roots grow on (ImportedGroom::body), its centre and scale
// of the default head: where the roots lie on a cap (within 15% of its
// radius, as noisy captures do, of a sphere in the default head's
// proportions: coordinates over its radii) of a head's size (0.4 to 2.5
// times the default), that sphere less `lift`; a cap spans at least 0.8 of
// its radius (a patch of roots fits any sphere). Else, a partial capture,
// the default head's size placed under the roots (the sphere of its radius
// less `lift` nearest to them and to their strands' first 3 cm) where it
// fits them so and the hair clears it; else the default head where it is
// (the file's coordinates taken as the head frame's). Then shrunk until no
// hair lies in it (ClearScale), at least to 0.4. True where fitted.
bool PlaceHead(const Polylines& p, double lift, Vec3* center, double* scale) {
  const BodyDef ref;
  std::vector<Vec3> q;
  const int stride = std::max(1, p.Count() / 20'000);
  for (int s = 0; s < p.Count(); s += stride)
    q.push_back((p.Root(s) - ref.head_center).cwiseQuotient(ref.head_radii));
  const double lift_units = lift / ref.head_radii.minCoeff();
  const SphereFit f = FitSphere(q);
  const double fit_scale = f.radius - lift_units;
  Vec3 lo = q.front(), hi = lo;
  for (const Vec3& v : q) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  const bool fitted = f.ok && f.rms <= 0.15 * f.radius && q.size() >= 8 && fit_scale > 0.4 &&
                      fit_scale < 2.5 && (hi - lo).maxCoeff() >= 0.8 * f.radius;
  *center = ref.head_center;
  *scale = 1.0;
  if (fitted) {
    *center += f.center.cwiseProduct(ref.head_radii);
    *scale = fit_scale;
  } else {
    // A patch of roots fits many spheres of one radius (turned about the
    // patch); the hair's first centimetres, which lie on the scalp as the
    // roots do, pin it. Taken where they lie within 15% of it and the
    // hair clears 90% of it: else this is not hair on a head.
    for (int s = 0; s < p.Count(); s += stride)
      for (const double at : {0.01, 0.02, 0.03})
        if (at <= p.Length(s))
          q.push_back((p.At(s, at) - ref.head_center).cwiseQuotient(ref.head_radii));
    const SphereFit under = FitSphereOfRadius(q, 1.0 + lift_units);
    const Vec3 placed = ref.head_center + under.center.cwiseProduct(ref.head_radii);
    if (under.ok && under.rms <= 0.15 * under.radius && ClearScale(p, placed, 1.0, lift) >= 0.9)
      *center = placed;
  }
  *scale = std::clamp(ClearScale(p, *center, std::min(*scale, 2.5), lift), 0.4, 2.5);
  return fitted;
}

// Whether the roots fit the default head's proportions better turned a
// quarter about +Y (a file whose head is longer along x than z: its face
// toward +x or -x). Which way the face is stays unknown without a mesh.
bool TurnsToFitHead(const Polylines& p) {
  const Vec3 r = BodyDef{}.head_radii;
  double misfit[2];
  for (int turned = 0; turned < 2; ++turned) {
    const Vec3 radii = turned ? Vec3(r.z(), r.y(), r.x()) : r;
    std::vector<Vec3> q;
    for (int s = 0; s < p.Count(); s += std::max(1, p.Count() / 20'000))
      q.push_back(p.Root(s).cwiseQuotient(radii));
    const SphereFit f = FitSphere(q);
    misfit[turned] = f.ok ? f.rms / f.radius : std::numeric_limits<double>::max();
  }
  return misfit[1] < 0.8 * misfit[0];  // clearly better: a near-round head stays as it is
}

// Wisp w's skeleton, radii and strands from strands order[begin, end) of
// `p` (see ImportedGroom): nodes at equal arc lengths along its longest
// strand, each the mean of the strands that reach it; a shorter strand
// takes the nodes it reaches and its tip as the next (NaN past it).
void BuildWisp(const Polylines& p, const StrandSet& in, const std::vector<size_t>& in_first,
               const std::vector<int>& order, int begin, int end, int w, double floor,
               ImportedGroom* g) {
  const int nn = g->nnode;
  double longest = 0.0;
  for (int k = begin; k < end; ++k) longest = std::max(longest, p.Length(order[k]));
  const double ds = longest / (nn - 1);
  auto reach = [&](int s) {  // the last node at or before the strand's tip
    return std::min(nn - 1, static_cast<int>(std::floor(p.Length(s) / ds + 1e-9)));
  };
  Vec3* skeleton = &g->skeleton[static_cast<size_t>(w) * nn];
  double* radius = &g->radius[static_cast<size_t>(w) * nn];
  for (int i = 0; i < nn; ++i) {
    Vec3 sum = Vec3::Zero();
    int n = 0;
    for (int k = begin; k < end; ++k)
      if (reach(order[k]) >= i) sum += p.At(order[k], i * ds), ++n;
    skeleton[i] = sum / n;  // n >= 1: the longest strand reaches every node
    // The disk whose strands would spread as these do: sqrt(2) times their
    // RMS distance from the skeleton. A wisp gathered at its roots can fan
    // out along its length; a strand beyond the radius is drawn there all
    // the same (offsets above 1).
    double sum2 = 0.0;
    for (int k = begin; k < end; ++k)
      if (reach(order[k]) >= i) sum2 += (p.At(order[k], i * ds) - skeleton[i]).squaredNorm();
    radius[i] = std::max(floor, std::sqrt(2.0 * sum2 / n));
  }
  for (int k = begin; k < end; ++k) {
    const int s = order[k], slot = k - begin, last = reach(s);
    float* out = &g->points[(static_cast<size_t>(w) * g->nstrand + slot) * nn * 3];
    for (int i = 0; i <= last; ++i)
      for (int d = 0; d < 3; ++d) out[3 * i + d] = static_cast<float>(p.At(s, i * ds)[d]);
    if (last + 1 < nn && p.Length(s) - last * ds > 0.05 * ds)  // the tip, short of the next node
      for (int d = 0; d < 3; ++d)
        out[3 * (last + 1) + d] = static_cast<float>(p.point[p.first[s + 1] - 1][d]);
    g->strand_color[static_cast<size_t>(w) * g->nstrand + slot] =
        StrandColor(in, p.source[s], in_first[p.source[s]]);
  }
}

// Caps every node's radius at kRadiusCap times the groom's median: a wisp
// the grouping left wide (strands of two neighbouring wisps) would collide
// as a capsule far fatter than its hair; its strands are drawn where they
// are all the same (offsets above 1).
void CapRadii(ImportedGroom* g) {
  constexpr double kRadiusCap = 2.0;
  std::vector<double> sorted = g->radius;
  if (sorted.empty()) return;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double cap = kRadiusCap * sorted[sorted.size() / 2];
  for (double& r : g->radius) r = std::min(r, cap);
}

// Lifts each wisp off the body where its rest skeleton comes nearer than
// its radius + 1 mm (as a generated groom is combed clear of it): from the
// root out, each node and all beyond it move out along the contact normal
// by what it lacks, its strands with it. Hair a file lays on the scalp
// would otherwise start inside the body, and the body pass pushes a
// capsule's far node out by up to ten times its depth a step
// (body_collision.cc), levering wisps up into the air.
void ClearBody(ImportedGroom* g) {
  const int nn = g->nnode;
  const PosedBody rest(g->body, HeadPose{});
  for (int w = 0; w < g->nwisp; ++w) {
    Vec3* skeleton = &g->skeleton[static_cast<size_t>(w) * nn];
    const double* r = &g->radius[static_cast<size_t>(w) * nn];
    Vec3 total = Vec3::Zero();
    for (int i = 0; i < nn; ++i) {
      skeleton[i] += total;
      // Node i ends capsule i and starts capsule i + 1 (of node i + 1's radius).
      const double reach = std::max(r[i], r[std::min(i + 1, nn - 1)]) + 0.001;
      for (int it = 0; it < 4; ++it) {
        double s;
        const BodyContact c = CapsuleBodyContact(rest, skeleton[i], skeleton[i], reach, &s);
        if (c.depth <= 0.0) break;
        skeleton[i] += c.depth * c.normal;
        total += c.depth * c.normal;
      }
      for (int k = 0; k < g->nstrand; ++k) {
        float* p = &g->points[((static_cast<size_t>(w) * g->nstrand + k) * nn + i) * 3];
        for (int d = 0; d < 3; ++d) p[d] += static_cast<float>(total[d]);
      }
    }
  }
}

Status Validate(const StrandSet& in, const ImportOptions& o) {
  if (in.StrandCount() == 0) return InvalidArgument("groom_file: holds no strand to simulate");
  if (!(o.scale >= 0.0) || o.scale > 1e3) return InvalidArgument("scale: must be in [0, 1000]");
  if (o.strands_per_wisp < 0 || o.strands_per_wisp > 256)
    return InvalidArgument("strands_per_wisp: must be in [1, 256] (0: chosen from the count)");
  if (o.nodes_per_skeleton < 3 || o.nodes_per_skeleton > 64)
    return InvalidArgument("nodes_per_skeleton: must be in [3, 64]");
  if ((o.frame == nullptr) != (o.head == nullptr))
    return InvalidArgument("import: a placed head needs its frame, and a frame its head");
  return Status::Ok();
}

}  // namespace

Status WispsFromStrands(const StrandSet& in, const ImportOptions& o, ImportedGroom* out) {
  *out = ImportedGroom{};
  if (Status s = Validate(in, o); !s.ok()) return s;
  // Each strand takes a slot of nodes_per_skeleton points at least.
  if (Status s = CheckImportedPoints(in.StrandCount(), 1, o.nodes_per_skeleton, o.max_points);
      !s.ok())
    return s;
  ImportReport report;
  report.strands_in_file = in.StrandCount() + in.dropped;
  report.dropped_by_reader = in.dropped;
  report.scale_guessed = !(o.scale > 0.0);
  report.up_guessed = o.up == UpAxis::kAuto;
  FileFrame frame = o.frame != nullptr ? *o.frame : GuessHairFrame(in, o.scale, o.up);
  Polylines p = MapStrands(in, frame, &report.dropped_zero_length);
  if (p.Count() > 0) p = Keep(p, NotOutliers(p, &report.dropped_outliers));
  if (p.Count() == 0)
    return InvalidArgument("groom_file: none of its " + std::to_string(report.strands_in_file) +
                           " strands has two distinct points within 3 m of the others at " +
                           std::to_string(frame.scale) + " m per unit (set scale)");
  report.fibre_radius = FibreRadius(in, frame.scale, &report.fibre_radius_from);

  ImportedGroom g;
  if (o.head != nullptr) {
    g.body = *o.head;
  } else {
    // The head fitted to the roots, moved with the hair to where the
    // default head is (the named views and regions look there).
    constexpr double kLift = 0.003;  // m: a generated root's height over the scalp
    const bool turned = TurnsToFitHead(p);
    if (turned) {
      frame.turns = (frame.turns + 1) % 4;
      for (Vec3& v : p.point) v = Vec3(v.z(), v.y(), -v.x());  // as FileFrame::Turn
    }
    Vec3 center;
    double scale;
    report.head_fitted = PlaceHead(p, kLift, &center, &scale);
    if (turned && !report.head_fitted) {  // no head to turn for: as the file has it
      frame.turns = (frame.turns + 3) % 4;
      for (Vec3& v : p.point) v = Vec3(-v.z(), v.y(), v.x());
      PlaceHead(p, kLift, &center, &scale);
    }
    const BodyDef ref;
    const Vec3 move = ref.head_center - center;
    for (Vec3& v : p.point) v += move;
    frame.offset += move;
    g.body.head_center = ref.head_center;
    g.body.head_radii = scale * ref.head_radii;
    PlaceNeckAndShoulders(ref.head_center, scale, &g.body);
  }
  const int nn = o.nodes_per_skeleton, strands = p.Count();
  std::vector<Eigen::Matrix<double, 6, 1>> feature(strands);
  for (int s = 0; s < strands; ++s) feature[s] << p.Root(s), p.At(s, 0.5 * p.Length(s));
  // Unset: about kImportWisps wisps (a file of a few hundred strands is
  // every strand a wisp, whose strands would lie centimetres apart).
  const int per = o.strands_per_wisp > 0
                      ? o.strands_per_wisp
                      : std::clamp((strands + kImportWisps - 1) / kImportWisps, 1, 256);
  const int wisps = (strands + per - 1) / per;
  if (Status s = CheckImportedPoints(wisps, per, nn, o.max_points); !s.ok()) return s;
  std::vector<int> order(strands), ends;
  std::iota(order.begin(), order.end(), 0);
  Split(feature, &order, 0, strands, wisps, &ends);
  Refine(feature, per, &order, &ends);

  g.nwisp = wisps;
  g.nnode = nn;
  g.nstrand = per;
  g.strands = strands;
  g.dropped = in.dropped + report.dropped_zero_length + report.dropped_outliers;
  g.scale = frame.scale;
  g.skeleton.resize(static_cast<size_t>(wisps) * nn);
  g.radius.assign(static_cast<size_t>(wisps) * nn, 0.0);
  g.points.assign(static_cast<size_t>(wisps) * per * nn * 3, std::nanf(""));
  g.strand_color.assign(static_cast<size_t>(wisps) * per, GroomDef{}.color);
  std::vector<size_t> in_first(in.StrandCount() + 1, 0);  // each file strand's first point
  for (int s = 0; s < in.StrandCount(); ++s)
    in_first[s + 1] = in_first[s] + in.points_per_strand[s];
  for (int w = 0, begin = 0; w < wisps; begin = ends[w], ++w)
    BuildWisp(p, in, in_first, order, begin, ends[w], w, report.fibre_radius, &g);
  CapRadii(&g);
  ClearBody(&g);
  g.head_fitted = report.head_fitted;
  report.frame = frame;
  g.report = std::move(report);
  *out = std::move(g);
  return Status::Ok();
}

Status CheckImportedPoints(int64_t wisps, int64_t strands_per_wisp, int64_t nodes,
                           int64_t max_points) {
  const int64_t points = wisps * strands_per_wisp * nodes;
  if (max_points <= 0 || points <= max_points) return Status::Ok();
  return {StatusCode::kResourceExhausted,
          std::to_string(points) + " strand points (wisps x strands per wisp x nodes) exceed " +
              std::to_string(max_points) +
              " (fewer nodes_per_skeleton, or a file with fewer strands)"};
}

GroomDef ImportedGroomDef(std::shared_ptr<const ImportedGroom> imported, uint64_t seed) {
  GroomDef g;
  g.seed = seed;
  g.wisp_count = imported->nwisp;
  g.strands_per_wisp = imported->nstrand;
  g.nodes_per_skeleton = imported->nnode;
  g.children_per_wisp = 0;
  g.imported = std::move(imported);
  return g;
}

}  // namespace hairsim
