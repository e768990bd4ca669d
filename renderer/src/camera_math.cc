#include "camera_math.h"

#include <algorithm>
#include <cmath>

namespace hairsim {

Mat4f LookAt(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 f = (target - eye).normalized();
  const Vec3 s = f.cross(up).normalized();
  const Vec3 u = s.cross(f);
  Mat4f m = Mat4f::Identity();
  m.block<1, 3>(0, 0) = s.cast<float>().transpose();
  m.block<1, 3>(1, 0) = u.cast<float>().transpose();
  m.block<1, 3>(2, 0) = -f.cast<float>().transpose();
  m(0, 3) = static_cast<float>(-s.dot(eye));
  m(1, 3) = static_cast<float>(-u.dot(eye));
  m(2, 3) = static_cast<float>(f.dot(eye));
  return m;
}

Mat4f Perspective(double fov_y, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(0.5 * fov_y);
  Mat4f m = Mat4f::Zero();
  m(0, 0) = static_cast<float>(t / aspect);
  m(1, 1) = static_cast<float>(t);
  m(2, 2) = static_cast<float>((f + n) / (n - f));
  m(2, 3) = static_cast<float>(2 * f * n / (n - f));
  m(3, 2) = -1.0f;
  return m;
}

Mat4f Ortho(double r, double n, double f) {
  Mat4f m = Mat4f::Identity();
  m(0, 0) = m(1, 1) = static_cast<float>(1.0 / r);
  m(2, 2) = static_cast<float>(-2.0 / (f - n));
  m(2, 3) = static_cast<float>(-(f + n) / (f - n));
  return m;
}

std::array<int, 4> ScreenBounds(const std::vector<float>& position, const Mat4f& vp, int w, int h) {
  float lo[2] = {1e30f, 1e30f}, hi[2] = {-1e30f, -1e30f};
  for (size_t i = 0; i + 2 < position.size(); i += 3) {
    const Eigen::Vector4f c =
        vp * Eigen::Vector4f(position[i], position[i + 1], position[i + 2], 1);
    if (!(c.w() > 1e-6f)) return {0, 0, w, h};
    const float x = (c.x() / c.w() * 0.5f + 0.5f) * w, y = (c.y() / c.w() * 0.5f + 0.5f) * h;
    lo[0] = std::min(lo[0], x), hi[0] = std::max(hi[0], x);
    lo[1] = std::min(lo[1], y), hi[1] = std::max(hi[1], y);
  }
  if (!(lo[0] <= hi[0] && lo[1] <= hi[1])) return {0, 0, 0, 0};  // no vertices
  const int size[2] = {w, h};
  int a[2], b[2];
  for (int k = 0; k < 2; ++k) {
    a[k] = static_cast<int>(std::clamp(lo[k] - 1.0f, 0.0f, static_cast<float>(size[k])));
    b[k] = static_cast<int>(std::clamp(hi[k] + 2.0f, 0.0f, static_cast<float>(size[k])));
  }
  return {a[0], a[1], b[0] - a[0], b[1] - a[1]};
}

}  // namespace hairsim
