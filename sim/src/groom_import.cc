#include "hairsim/sim/groom_import.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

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
    const Vec3 v(q[0], q[1], q[2]);
    // +Z up (x, y, z) -> +Y up (x, z, -y): a right-handed turn about x.
    p[k] = scale * (up == UpAxis::kZ ? Vec3(v.x(), v.z(), -v.y()) : v);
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
  return extent > 500.0 ? 0.001 : extent > 5.0 ? 0.01 : 1.0;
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

// The cross-section frames BuildStrandGeometry places strands in, along a
// skeleton at rest (see CrossSectionFrames).
void RestFrames(const Polyline& skeleton, const Vec3& hint, std::vector<Frame>* frames) {
  const Vec3 t1 = (skeleton[1] - skeleton[0]).normalized();
  CrossSectionFrames(MakeFrame(t1, hint), skeleton.data(), static_cast<int>(skeleton.size()),
                     frames->data());
}

// The mean of a strand's point colours, in [0, 1], or brown where the file
// has none (or none that is finite).
Vec3 StrandColor(const StrandSet& in, int strand, size_t first) {
  if (in.color.empty()) return Vec3(0.30, 0.20, 0.12);
  Vec3 sum = Vec3::Zero();
  const int n = in.points_per_strand[strand];
  for (int k = 0; k < n; ++k)
    for (int c = 0; c < 3; ++c) sum[c] += in.color[3 * (first + k) + c];
  const Vec3 mean = sum / n;
  return mean.allFinite() ? mean.cwiseMax(0.0).cwiseMin(1.0) : Vec3(0.30, 0.20, 0.12);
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

  ImportedGroom g;
  g.nwisp = wisps;
  g.nnode = nn;
  g.nstrand = per;
  g.strands = strands;
  g.dropped = in.dropped;
  g.scale = scale;
  g.skeleton.resize(static_cast<size_t>(wisps) * nn);
  g.radius.assign(wisps, 0.0);
  g.frame_hint.resize(wisps);
  g.offset.assign(static_cast<size_t>(wisps) * per * nn * 3, std::nanf(""));
  g.strand_color.assign(static_cast<size_t>(wisps) * per, Vec3(0.30, 0.20, 0.12));
  std::vector<Frame> frames(nn);
  for (int w = 0, begin = 0; w < wisps; begin = ends[w], ++w) {
    const int end = ends[w], n = end - begin;
    Polyline skeleton(nn, Vec3::Zero());
    for (int k = begin; k < end; ++k)
      for (int i = 0; i < nn; ++i) skeleton[i] += resampled[order[k]][i] / n;
    for (int i = 0; i < nn; ++i) g.skeleton[static_cast<size_t>(w) * nn + i] = skeleton[i];
    // Root frame's u: away from the hair's middle, across the first segment.
    const Vec3 t1 = (skeleton[1] - skeleton[0]).normalized();
    g.frame_hint[w] = t1.unitOrthogonal();
    RestFrames(skeleton, g.frame_hint[w], &frames);
    // Offsets in metres first; the radius holds them all (at least 1 mm).
    double radius = 1e-3;
    for (int k = begin; k < end; ++k)
      for (int i = 0; i < nn; ++i)
        radius = std::max(radius, (resampled[order[k]][i] - skeleton[i]).norm());
    g.radius[w] = radius;
    for (int k = begin; k < end; ++k) {
      const int slot = k - begin, s = order[k];
      for (int i = 0; i < nn; ++i) {
        const Vec3 d = (resampled[s][i] - skeleton[i]) / radius;
        float* o3 = &g.offset[((static_cast<size_t>(w) * per + slot) * nn + i) * 3];
        o3[0] = static_cast<float>(d.dot(frames[i].t));
        o3[1] = static_cast<float>(d.dot(frames[i].u));
        o3[2] = static_cast<float>(d.dot(frames[i].v));
      }
      g.strand_color[static_cast<size_t>(w) * per + slot] = StrandColor(in, s, first[s]);
    }
  }
  *out = std::move(g);
  return Status::Ok();
}

}  // namespace hairsim
