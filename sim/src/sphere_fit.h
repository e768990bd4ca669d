// The sphere nearest to a set of points: |q - c|^2 = r^2 fitted by linear
// least squares in (c, r^2 - |c|^2) (the algebraic fit), and its RMS
// distance from them. The home of the fit that the import's frame guess
// and its head fit share.
#pragma once

#include <cmath>
#include <vector>

#include "hairsim/sim/math.h"

namespace hairsim {

struct SphereFit {
  Vec3 center = Vec3::Zero();
  double radius = 0.0;
  double rms = 0.0;  // RMS of |q - c| - r over the points
  bool ok = false;   // false for fewer than 4 points or a degenerate set
};

inline SphereFit FitSphere(const std::vector<Vec3>& q) {
  SphereFit f;
  if (q.size() < 4) return f;
  Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
  Eigen::Vector4d atb = Eigen::Vector4d::Zero();
  for (const Vec3& p : q) {
    const Eigen::Vector4d row(2 * p.x(), 2 * p.y(), 2 * p.z(), 1.0);
    ata += row * row.transpose();
    atb += row * p.squaredNorm();
  }
  const Eigen::Vector4d x = ata.ldlt().solve(atb);
  f.center = x.head<3>();
  const double r2 = x[3] + f.center.squaredNorm();
  if (!x.allFinite() || !(r2 > 0.0)) return f;
  f.radius = std::sqrt(r2);
  double sum = 0.0;
  for (const Vec3& p : q) sum += std::pow((p - f.center).norm() - f.radius, 2);
  f.rms = std::sqrt(sum / q.size());
  f.ok = std::isfinite(f.rms);
  return f;
}

}  // namespace hairsim
