#include "hairsim/sim/groom_import.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

#include "hairsim/sim/groom.h"
#include "skeleton.h"

namespace hairsim {
namespace {

// A strand of the file in metres, +Y up, resampled by arc length to the
// model's node count.
using Polyline = std::vector<Vec3>;

// The strand's points in the head frame.
Polyline ToMetres(const StrandSet& in, size_t first, int count, double scale, UpAxis up) {
  Polyline p(count);
  for (int k = 0; k < count; ++k) {
    const float* q = &in.position[3 * (first + k)];
    p[k] = FileToHeadFrame(Vec3(q[0], q[1], q[2]), scale, up);
  }
  return p;
}

// nnode points at equal arc length along p (p has >= 2 points).
Polyline Resample(const Polyline& p, int nnode) {
  std::vector<double> s(p.size(), 0.0);
  for (size_t k = 1; k < p.size(); ++k) s[k] = s[k - 1] + (p[k] - p[k - 1]).norm();
  Polyline out(nnode);
  size_t k = 0;
  for (int i = 0; i < nnode; ++i) {
    const double at = s.back() * i / (nnode - 1);
    while (k + 2 < p.size() && s[k + 1] < at) ++k;
    const double len = s[k + 1] - s[k];
    const double f = len > 0.0 ? std::clamp((at - s[k]) / len, 0.0, 1.0) : 0.0;
    out[i] = p[k] + f * (p[k + 1] - p[k]);
  }
  return out;
}

// Metres per file unit (see ImportOptions::scale): from the hair's extent.
double GuessScale(const StrandSet& in) {
  float lo[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                 std::numeric_limits<float>::max()};
  float hi[3] = {-lo[0], -lo[1], -lo[2]};
  for (size_t k = 0; k < in.position.size(); ++k) {
    lo[k % 3] = std::min(lo[k % 3], in.position[k]);
    hi[k % 3] = std::max(hi[k % 3], in.position[k]);
  }
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  return GuessMetresPerUnit(extent);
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

// The default head in the roots' place (see ImportedGroom::body). In the
// default head's proportions (coordinates over its radii) its ellipsoid is
// a unit sphere, so a sphere |q - c|^2 = R^2 fit to the roots there, by
// linear least squares in (c, R^2 - |c|^2), gives its centre and scale; the
// head's surface is `lift` below the roots (where a generated groom's roots
// sit). False where the roots lie on no such cap.
bool FitHead(const std::vector<Vec3>& roots, double lift, BodyDef* out) {
  const BodyDef ref;
  if (roots.size() < 8) return false;
  Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
  Eigen::Vector4d atb = Eigen::Vector4d::Zero();
  for (const Vec3& p : roots) {
    const Vec3 q = (p - ref.head_center).cwiseQuotient(ref.head_radii);
    const Eigen::Vector4d row(2 * q.x(), 2 * q.y(), 2 * q.z(), 1.0);
    ata += row * row.transpose();
    atb += row * q.squaredNorm();
  }
  const Eigen::Vector4d x = ata.ldlt().solve(atb);
  const Vec3 c = x.head<3>();
  const double r2 = x[3] + c.squaredNorm();
  if (!x.allFinite() || !(r2 > 0.0)) return false;
  const double r = std::sqrt(r2);
  double residual = 0.0;
  for (const Vec3& p : roots) {
    const Vec3 q = (p - ref.head_center).cwiseQuotient(ref.head_radii);
    residual += std::pow((q - c).norm() - r, 2);
  }
  if (std::sqrt(residual / roots.size()) > 0.1 * r) return false;
  // The roots' sphere, less the lift, in metres: the head's scale.
  const double scale = r - lift / ref.head_radii.minCoeff();
  if (!(scale > 0.4 && scale < 2.5)) return false;
  BodyDef b;
  b.head_center = ref.head_center + c.cwiseProduct(ref.head_radii);
  b.head_radii = scale * ref.head_radii;
  PlaceNeckAndShoulders(b.head_center, scale, &b);
  if (!ValidateBodyDef(b).ok()) return false;
  *out = b;
  return true;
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
  if (o.strands_per_wisp < 1 || o.strands_per_wisp > 256)
    return InvalidArgument("strands_per_wisp: must be in [1, 256]");
  if (o.nodes_per_skeleton < 3 || o.nodes_per_skeleton > 64)
    return InvalidArgument("nodes_per_skeleton: must be in [3, 64]");
  return Status::Ok();
}

}  // namespace

Status WispsFromStrands(const StrandSet& in, const ImportOptions& o, ImportedGroom* out) {
  *out = ImportedGroom{};
  if (Status s = Validate(in, o); !s.ok()) return s;
  const double scale = o.scale > 0.0 ? o.scale : GuessScale(in);
  const int nn = o.nodes_per_skeleton, strands = in.StrandCount();
  // Every strand resampled, and its features: root and mid-length point.
  std::vector<Polyline> resampled(strands);
  std::vector<Eigen::Matrix<double, 6, 1>> feature(strands);
  std::vector<size_t> first(strands + 1, 0);  // each strand's first point
  for (int s = 0; s < strands; ++s) first[s + 1] = first[s] + in.points_per_strand[s];
  for (int s = 0; s < strands; ++s) {
    const Polyline p = ToMetres(in, first[s], in.points_per_strand[s], scale, o.up);
    for (const Vec3& q : p)
      if (!(q.cwiseAbs().maxCoeff() <= 5.0))
        return InvalidArgument("groom_file: strand " + std::to_string(s) +
                               " lies more than 5 m from the origin at a scale of " +
                               std::to_string(scale) + " m per unit (set scale)");
    resampled[s] = Resample(p, nn);
    feature[s] << resampled[s][0], resampled[s][nn / 2];
  }
  const int per = o.strands_per_wisp;
  const int wisps = (strands + per - 1) / per;
  std::vector<int> order(strands), ends;
  std::iota(order.begin(), order.end(), 0);
  Split(feature, &order, 0, strands, wisps, &ends);
  Refine(feature, per, &order, &ends);

  ImportedGroom g;
  g.nwisp = wisps;
  g.nnode = nn;
  g.nstrand = per;
  g.strands = strands;
  g.dropped = in.dropped;
  g.scale = scale;
  g.skeleton.resize(static_cast<size_t>(wisps) * nn);
  g.radius.assign(static_cast<size_t>(wisps) * nn, 0.0);
  g.points.assign(static_cast<size_t>(wisps) * per * nn * 3, std::nanf(""));
  g.strand_color.assign(static_cast<size_t>(wisps) * per, GroomDef{}.color);
  for (int w = 0, begin = 0; w < wisps; begin = ends[w], ++w) {
    const int end = ends[w], n = end - begin;
    Polyline skeleton(nn, Vec3::Zero());
    for (int k = begin; k < end; ++k)
      for (int i = 0; i < nn; ++i) skeleton[i] += resampled[order[k]][i] / n;
    for (int i = 0; i < nn; ++i) g.skeleton[static_cast<size_t>(w) * nn + i] = skeleton[i];
    // Each node's radius: the disk whose strands would spread as these do,
    // sqrt(2) times their RMS distance from the skeleton (at least 1 mm). A
    // wisp gathered at its roots can fan out along its length; a strand
    // beyond the radius is drawn there all the same (offsets above 1).
    double* radius = &g.radius[static_cast<size_t>(w) * nn];
    for (int i = 0; i < nn; ++i) {
      double sum2 = 0.0;
      for (int k = begin; k < end; ++k)
        sum2 += (resampled[order[k]][i] - skeleton[i]).squaredNorm();
      radius[i] = std::max(1e-3, std::sqrt(2.0 * sum2 / n));
    }
  }
  CapRadii(&g);
  for (int w = 0, begin = 0; w < wisps; begin = ends[w], ++w)
    for (int k = begin; k < ends[w]; ++k) {
      const int slot = k - begin, s = order[k];
      float* p = &g.points[(static_cast<size_t>(w) * per + slot) * nn * 3];
      for (int i = 0; i < nn; ++i)
        for (int d = 0; d < 3; ++d) p[3 * i + d] = static_cast<float>(resampled[s][i][d]);
      g.strand_color[static_cast<size_t>(w) * per + slot] = StrandColor(in, s, first[s]);
    }
  // The head from every strand's root, the lift a generated groom gives.
  std::vector<Vec3> roots(strands);
  for (int s = 0; s < strands; ++s) roots[s] = resampled[s][0];
  double root_radius = 0.0;  // mean over the wisps, m
  for (int w = 0; w < wisps; ++w) root_radius += g.radius[static_cast<size_t>(w) * nn] / wisps;
  g.head_fitted = FitHead(roots, root_radius + 0.001, &g.body);
  ClearBody(&g);
  *out = std::move(g);
  return Status::Ok();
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
