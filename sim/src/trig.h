// Sine and two-argument arctangent for the step's per-node loops: plain
// double arithmetic (no table, no call, no branch on the data but selects),
// so each gives the same bits on every machine and build and GCC can
// vectorise loops over them, where libm's are calls of ~50 cycles each.
// Accuracy against the exact values (trig_test): within 2 ulp of libm for
// the arguments the step meets.
#pragma once

#include <cmath>

namespace hairsim {

// c[0] + c[1] z + ... + c[7] z^7 (c: 8 coefficients) by Estrin's scheme:
// pairs, then pairs of pairs, so the chain is four products deep where
// Horner's is eight (the latency the step's per-node loops wait on).
inline double Poly8(double z, const double* c) {
  const double z2 = z * z, z4 = z2 * z2;
  const double p01 = c[0] + c[1] * z, p23 = c[2] + c[3] * z;
  const double p45 = c[4] + c[5] * z, p67 = c[6] + c[7] * z;
  return (p01 + z2 * p23) + z4 * (p45 + z2 * p67);
}

// The same to c[8] z^8 (c: 9 coefficients).
inline double Poly9(double z, const double* c) {
  const double z4 = (z * z) * (z * z);
  return Poly8(z, c) + (z4 * z4) * c[8];
}

// sin x, rad. Within 2 ulp for |x| < 2^22, or within 1e-30 near the
// zeros at multiples of pi (where the reduction's last part shows); beyond
// 2^22 the reduction loses bits (the value stays in [-1, 1]). Cody-Waite
// reduction by pi/2 in three parts (the first two with 30 significant
// bits, so n * part is exact for |n| < 2^23), then the Taylor series of
// sin and cos on [-pi/4, pi/4] to within 1e-19.
inline double FastSin(double x) {
  constexpr double kTwoOverPi = 0.6366197723675814;
  constexpr double kPio2a = 1.570796325802803, kPio2b = 9.920935791635221e-10,
                   kPio2c = 5.170182981794105e-19;
  // Round to nearest by the 1.5 * 2^52 trick: exact for |x 2/pi| < 2^51,
  // and a vector operation where nearbyint is a call.
  constexpr double kRound = 6755399441055744.0;
  const double n = (x * kTwoOverPi + kRound) - kRound;
  const double r = ((x - n * kPio2a) - n * kPio2b) - n * kPio2c;
  const double r2 = r * r;
  // sin r = r (1 - r^2/3! + r^4/5! - ...), to r^17; cos r to r^16.
  static constexpr double kSin[8] = {
      -1.0 / 6,        1.0 / 120,        -1.0 / 5040,          1.0 / 362880,
      -1.0 / 39916800, 1.0 / 6227020800, -1.0 / 1307674368000, 1.0 / 355687428096000};
  static constexpr double kCos[8] = {
      -0.5,           1.0 / 24,        -1.0 / 720,         1.0 / 40320,
      -1.0 / 3628800, 1.0 / 479001600, -1.0 / 87178291200, 1.0 / 20922789888000};
  const double s = r + r * r2 * Poly8(r2, kSin);
  const double c = 1.0 + r2 * Poly8(r2, kCos);
  // Quadrant q = n mod 4 (0, 1, 2, 3: sin, cos, -sin, -cos), chosen by
  // arithmetic that is exact (q, its halves and the products by 0 and 1
  // are), so a loop of calls stays a vector loop: no branch, no int64.
  const double q = n - 4.0 * std::floor(n * 0.25);
  const double half = std::floor(q * 0.5), odd = q - 2.0 * half;
  return ((1.0 - odd) * s + odd * c) * (1.0 - 2.0 * half);
}

// atan2(y, x), rad, in [-pi, pi]; 0 when both are 0. Within 2 ulp.
// The ratio t = min/max of |x|, |y| in [0, 1] is moved to within
// tan(pi/24) of zero by atan t = atan c_k + atan((t - c_k) / (1 + t c_k)),
// c_k = tan(k pi/12) rounded, atan c_k in two parts (hi + lo, so the sum
// does not lose the constant's last bit), and the Taylor series (to r^19,
// within 1e-20) does the rest; then the octant and quadrant put it back.
inline double FastAtan2(double y, double x) {
  constexpr double kPi = 3.141592653589793, kPio2 = 1.5707963267948966;
  const double ax = std::fabs(x), ay = std::fabs(y);
  const double big = ax > ay ? ax : ay, small = ax > ay ? ay : ax;
  const double t = big > 0.0 ? small / big : small + big;  // 0 / 0 is 0; NaN stays
  // Borders tan(pi/24), tan(3 pi/24), tan(5 pi/24).
  const int k = (t > 0.13165249758739583) + (t > 0.41421356237309503) + (t > 0.76732698797895982);
  // c_k, and atan c_k = k pi/12 plus c_k's rounding, as hi + lo.
  static constexpr double kC[4] = {0.0, 0.2679491924311227, 0.5773502691896257, 1.0};
  static constexpr double kHi[4] = {0.0, 0.2617993877991494, 0.5235987755982988,
                                    0.7853981633974483};
  static constexpr double kLo[4] = {0.0, 1.8752499114174e-17, 3.2330503585443845e-17,
                                    3.061616997868383e-17};
  const double ck = kC[k];
  // Most calls (a bend spring's small angles) have k = 0, where r = t.
  const double r = k == 0 ? t : (t - ck) / (1.0 + t * ck);
  const double r2 = r * r;
  static constexpr double kAtan[9] = {1.0 / 3,   -1.0 / 5, 1.0 / 7,   -1.0 / 9, 1.0 / 11,
                                      -1.0 / 13, 1.0 / 15, -1.0 / 17, 1.0 / 19};
  const double atan_r = r - r * r2 * Poly9(r2, kAtan);
  double a = kHi[k] + (atan_r + kLo[k]);  // atan t, in [0, pi/4]
  a = ay > ax ? kPio2 - a : a;            // atan(ay / ax) in [0, pi/2]
  a = x < 0.0 ? kPi - a : a;
  return y < 0.0 ? -a : a;
}

}  // namespace hairsim
