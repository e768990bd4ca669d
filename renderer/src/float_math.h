// Float arithmetic in Eigen's order of operations for the strand passes'
// vector loops: written out on plain floats, it gives the same bits as the
// Eigen expressions of the same maths.
#pragma once

#include <Eigen/Core>

namespace hairsim {

// Eigen's order of a 3-vector dot product, x0 + (x1 + x2), for vector loops.
inline float Dot3(float ax, float ay, float az, float bx, float by, float bz) {
  return ax * bx + (ay * by + az * bz);
}

// A 4x4 matrix as plain rows, applied to (p, 1) as Eigen's
// m * p.homogeneous() does it (columns 0..2 in order, then column 3), for
// the vector loops below.
struct Rows4 {
  float r[4][4];
  explicit Rows4(const Eigen::Matrix4f& m) {
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) r[i][j] = m(i, j);
  }
  void Apply(float px, float py, float pz, float c[4]) const {
    for (int i = 0; i < 4; ++i) c[i] = ((r[i][0] * px + r[i][1] * py) + r[i][2] * pz) + r[i][3];
  }
};

}  // namespace hairsim
