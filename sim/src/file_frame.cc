#include "hairsim/sim/file_frame.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "sphere_fit.h"

namespace hairsim {
namespace {

constexpr std::array<UpAxis, 6> kAxes = {UpAxis::kX,    UpAxis::kY,    UpAxis::kZ,
                                         UpAxis::kNegX, UpAxis::kNegY, UpAxis::kNegZ};

// The file direction of an up axis.
Vec3 AxisVector(UpAxis up) {
  switch (up) {
    case UpAxis::kX:
      return Vec3::UnitX();
    case UpAxis::kZ:
      return Vec3::UnitZ();
    case UpAxis::kNegX:
      return -Vec3::UnitX();
    case UpAxis::kNegY:
      return -Vec3::UnitY();
    case UpAxis::kNegZ:
      return -Vec3::UnitZ();
    default:
      return Vec3::UnitY();
  }
}

// The right-handed turn taking `up` to +Y (a quarter or half turn).
Vec3 UpTurn(const Vec3& v, UpAxis up) {
  switch (up) {
    case UpAxis::kX:
      return Vec3(-v.y(), v.x(), v.z());  // about +Z
    case UpAxis::kZ:
      return Vec3(v.x(), v.z(), -v.y());  // about +X
    case UpAxis::kNegX:
      return Vec3(v.y(), -v.x(), v.z());  // about -Z
    case UpAxis::kNegY:
      return Vec3(-v.x(), -v.y(), v.z());  // half a turn about +Z
    case UpAxis::kNegZ:
      return Vec3(v.x(), -v.z(), v.y());  // about -X
    default:
      return v;
  }
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Every `stride`-th of n items, at most `cap` of them.
size_t Stride(size_t n, size_t cap) {
  return std::max<size_t>(1, (n + cap - 1) / cap);
}

// What the scale guess weighs, in file units (0: the cue says nothing).
struct ScaleCues {
  double extent = 0, length = 0, segment = 0, spacing = 0, head = 0;
};

// How far from a human head's (log, weighted) the cues lie at `scale`.
// Typical values and weights (decisions): the hair's box 0.35 m, a strand
// 0.2 m, a segment 4 mm and the roots' spacing 3 mm (resampling and
// density vary these most: half weight), the head's sphere 9 cm (twice:
// it says the most when the roots lie on one). Nothing a hair file holds
// spans 2.5 m.
double ScaleMisfit(const ScaleCues& c, double scale) {
  double misfit = 0.0;
  auto cue = [&](double v, double typical, double weight) {
    if (v > 0.0) misfit += weight * std::abs(std::log(scale * v / typical));
  };
  cue(c.extent, 0.35, 1.0);
  cue(c.length, 0.2, 1.0);
  cue(c.segment, 0.004, 0.5);
  cue(c.spacing, 0.003, 0.5);
  cue(c.head, 0.09, 2.0);
  if (scale * c.extent > 2.5) misfit += 20.0;
  return misfit;
}

// The median distance from a sample of the roots to their nearest other root.
double RootSpacing(const std::vector<Vec3>& roots) {
  const size_t probe = Stride(roots.size(), 256), all = Stride(roots.size(), 4096);
  std::vector<double> nearest;
  for (size_t i = 0; i < roots.size(); i += probe) {
    double best = std::numeric_limits<double>::max();
    for (size_t j = 0; j < roots.size(); j += all) {
      const double d = (roots[i] - roots[j]).squaredNorm();
      if (j != i && d > 0.0) best = std::min(best, d);
    }
    if (best < std::numeric_limits<double>::max()) nearest.push_back(std::sqrt(best));
  }
  return Median(nearest);
}

}  // namespace

const char* UpAxisName(UpAxis up) {
  static constexpr const char* kNames[] = {"auto", "+x", "+y", "+z", "-x", "-y", "-z"};
  return kNames[static_cast<int>(up)];
}

bool ParseUpAxis(const std::string& name, UpAxis* out) {
  for (int k = 0; k <= static_cast<int>(UpAxis::kNegZ); ++k) {
    const auto up = static_cast<UpAxis>(k);
    const std::string n = UpAxisName(up);
    if (name == n || (n[0] == '+' && name == n.substr(1))) {
      *out = up;
      return true;
    }
  }
  return false;
}

Vec3 FileFrame::Turn(const Vec3& d) const {
  Vec3 v = UpTurn(d, up);
  for (int k = 0; k < (turns & 3); ++k) v = Vec3(v.z(), v.y(), -v.x());  // +90 degrees about +Y
  return v;
}

Vec3 FileFrame::Apply(const Vec3& p) const {
  return offset + Turn(scale * p);
}

double GuessMetresPerUnit(double extent) {
  return extent > 500.0 ? 0.001 : extent > 5.0 ? 0.01 : 1.0;
}

FileFrame GuessHairFrame(const StrandSet& in, double scale, UpAxis up) {
  FileFrame f;
  const int strands = in.StrandCount();
  std::vector<Vec3> roots;
  std::vector<double> lengths, segments;
  Vec3 falls = Vec3::Zero(), lo = Vec3::Constant(std::numeric_limits<double>::max());
  Vec3 hi = -lo;
  const size_t segment_stride = Stride(in.PointCount(), 200'000);
  size_t first = 0;
  for (int s = 0; s < strands; first += in.points_per_strand[s], ++s) {
    const int n = in.points_per_strand[s];
    auto point = [&](int k) {
      const float* q = &in.position[3 * (first + k)];
      return Vec3(q[0], q[1], q[2]);
    };
    double length = 0.0;
    for (int k = 0; k < n; ++k) {
      const Vec3 p = point(k);
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      if (k == 0) continue;
      const double d = (p - point(k - 1)).norm();
      length += d;
      if (d > 0.0 && (first + k) % segment_stride == 0) segments.push_back(d);
    }
    roots.push_back(point(0));
    lengths.push_back(length);
    const Vec3 fall = point(n - 1) - point(0);
    if (fall.norm() > 0.0) falls += fall.normalized();
  }
  // The roots' sphere: a cap, where they lie within 15% of its radius of
  // it and span at least half of it.
  std::vector<Vec3> sample;
  for (size_t i = 0; i < roots.size(); i += Stride(roots.size(), 20'000))
    sample.push_back(roots[i]);
  const SphereFit fit = FitSphere(sample);
  Vec3 rlo = roots.front(), rhi = rlo, centroid = Vec3::Zero();
  for (const Vec3& r : sample) rlo = rlo.cwiseMin(r), rhi = rhi.cwiseMax(r), centroid += r;
  centroid /= static_cast<double>(sample.size());
  const bool cap =
      fit.ok && fit.rms < 0.15 * fit.radius && (rhi - rlo).maxCoeff() > 0.5 * fit.radius;

  f.up = up;
  if (up == UpAxis::kAuto) {
    // Where the roots lie on a cap it says the most (hair may stand out
    // of a scalp as well as hang from it); the fall then counts half.
    Vec3 grows = falls.norm() > 0.0 ? Vec3(-falls.normalized()) : Vec3::Zero();
    if (cap && (centroid - fit.center).norm() > 0.0)
      grows = 0.5 * grows + (centroid - fit.center).normalized();
    f.up = UpAxis::kY;
    double best = 0.0;
    for (const UpAxis a : kAxes)
      if (grows.dot(AxisVector(a)) > best) best = grows.dot(AxisVector(a)), f.up = a;
  }
  f.scale = scale;
  if (!(scale > 0.0)) {
    ScaleCues c;
    c.extent = (hi - lo).maxCoeff();
    c.length = Median(lengths);
    c.segment = Median(segments);
    c.spacing = RootSpacing(roots);
    c.head = cap ? fit.radius : 0.0;
    double best = std::numeric_limits<double>::max();
    for (const double s : {0.001, 0.01, 1.0})
      if (const double m = ScaleMisfit(c, s); m < best) best = m, f.scale = s;
  }
  return f;
}

}  // namespace hairsim
