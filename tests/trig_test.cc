// FastSin and FastAtan2 (trig.h) against libm: within 2 ulp over the
// arguments the step meets and at the edges of their reductions.
// Label: unit.
#include "sim/src/trig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hairsim/sim/math.h"
#include "sim/src/rng.h"

namespace hairsim {
namespace {

// |a - b| in units in the last place of the larger magnitude (an ulp of
// the smallest normal for values near zero).
double Ulps(double a, double b) {
  const double m = std::max({std::fabs(a), std::fabs(b), std::numeric_limits<double>::min()});
  return std::fabs(a - b) / (std::nextafter(m, 2 * m + 1) - m);
}

TEST(Trig, SinIsWithinTwoUlpOfLibm) {
  Rng rng(3);
  double worst = 0.0;
  for (double range : {1.0, 10.0, 1e3, 1e5, 4e6}) {
    for (int k = 0; k < 200000; ++k) {
      const double x = rng.Uniform(-range, range);
      worst = std::max(worst, Ulps(FastSin(x), std::sin(x)));
    }
  }
  // The borders of the reduction, multiples of pi/4 and pi/2 and their
  // neighbours, and exact values.
  for (int m = -4000; m <= 4000; ++m)
    for (double x : {m * 0.7853981633974483, m * 1.5707963267948966})
      for (double y : {std::nextafter(x, -1e9), x, std::nextafter(x, 1e9)})
        if (std::fabs(FastSin(y) - std::sin(y)) > 1e-30)  // see trig.h
          worst = std::max(worst, Ulps(FastSin(y), std::sin(y)));
  EXPECT_LE(worst, 2.0);
  EXPECT_EQ(FastSin(0.0), 0.0);
  EXPECT_EQ(FastSin(1e-300), 1e-300);
  EXPECT_TRUE(std::isnan(FastSin(std::nan(""))));
}

TEST(Trig, Atan2IsWithinTwoUlpOfLibmInEveryQuadrant) {
  Rng rng(5);
  double worst = 0.0;
  for (double scale : {1e-6, 1.0, 1e6}) {
    for (int k = 0; k < 400000; ++k) {
      const double y = scale * rng.Uniform(-1, 1), x = scale * rng.Uniform(-1, 1);
      worst = std::max(worst, Ulps(FastAtan2(y, x), std::atan2(y, x)));
    }
  }
  // Small angles (a bend spring's), the axes, the diagonals and the
  // borders of the reduction (tan of odd multiples of pi/24).
  for (int k = 0; k < 100000; ++k) {
    const double a = rng.Uniform(-1e-3, 1e-3);
    worst = std::max(worst, Ulps(FastAtan2(a, 1.0), std::atan2(a, 1.0)));
  }
  for (double t : {0.13165249758739583, 0.41421356237309503, 0.76732698797895982, 1.0})
    for (double u : {std::nextafter(t, 0.0), t, std::nextafter(t, 2.0)})
      for (double sy : {-1.0, 1.0})
        for (double sx : {-1.0, 1.0}) {
          worst = std::max(worst, Ulps(FastAtan2(sy * u, sx), std::atan2(sy * u, sx)));
          worst = std::max(worst, Ulps(FastAtan2(sy, sx * u), std::atan2(sy, sx * u)));
        }
  EXPECT_LE(worst, 2.0);
  EXPECT_EQ(FastAtan2(0.0, 0.0), 0.0);
  EXPECT_EQ(FastAtan2(0.0, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(FastAtan2(1.0, 0.0), 0.5 * kPi);
  EXPECT_DOUBLE_EQ(FastAtan2(0.0, -1.0), kPi);
  EXPECT_DOUBLE_EQ(FastAtan2(-1.0, 0.0), -0.5 * kPi);
  EXPECT_TRUE(std::isnan(FastAtan2(std::nan(""), 1.0)));
}

}  // namespace
}  // namespace hairsim
