// Eight thin lines (strand_walk.h's ThinLine) walked side by side, one a
// lane of AVX2 vectors: step j of every line at once. A hanging strand's
// segments are ~5 steps long and its thin walk costs per step, not per
// segment (docs/PERFORMANCE.md), so the lines of eight segments share the
// step's arithmetic instead of their set-up. Every lane computes WalkThin's
// operations in WalkThin's order (no FMA), so each fragment has the same
// index, t, depth and coverage, bit for bit.
#pragma once

#if defined(__AVX2__)
#define HAIRSIM_THIN_LANES 1
#include <immintrin.h>

#include <algorithm>
#include <cstdint>

#include "strand_walk.h"

namespace hairsim {

// std::clamp(x, lo, hi) lane by lane, the same result: std::clamp is
// x < lo ? lo : (hi < x ? hi : x), and _mm256_max_ps(a, b) is a > b ? a :
// b, _mm256_min_ps(a, b) a < b ? a : b.
inline __m256 Clamp8(__m256 x, __m256 lo, __m256 hi) {
  return _mm256_min_ps(hi, _mm256_max_ps(lo, x));
}

// Up to eight ThinLines as lanes; lanes past `count` take no step.
struct ThinLanes {
  static constexpr int kLanes = 8;
  alignas(32) float aM[kLanes], aN[kLanes], dN[kLanes], inv_dM[kLanes], k[kLanes];
  alignas(32) float za[kLanes], dz[kLanes], n_lo[kLanes], n_hi[kLanes];
  alignas(32) int32_t m0[kLanes], steps[kLanes], cM0[kLanes], cN0[kLanes], cN1[kLanes];
  alignas(32) int32_t strideM[kLanes], strideN[kLanes];
  int count = 0;

  // Appends l as lane `count`; returns the lane.
  int Add(const ThinLine& l) {
    const int i = count++;
    aM[i] = l.aM, aN[i] = l.aN, dN[i] = l.dN, inv_dM[i] = l.inv_dM, k[i] = l.k;
    za[i] = l.za, dz[i] = l.dz, n_lo[i] = l.n_lo, n_hi[i] = l.n_hi;
    m0[i] = l.m0, steps[i] = l.m1 - l.m0 + 1, cM0[i] = l.cM0, cN0[i] = l.cN0, cN1[i] = l.cN1;
    strideM[i] = l.strideM, strideN[i] = l.strideN;
    return i;
  }
  // The unused lanes take no step.
  void Pad() {
    for (int i = count; i < kLanes; ++i) {
      aM[i] = aN[i] = dN[i] = inv_dM[i] = k[i] = za[i] = dz[i] = n_lo[i] = n_hi[i] = 0.0f;
      m0[i] = steps[i] = cM0[i] = cN0[i] = cN1[i] = strideM[i] = strideN[i] = 0;
    }
  }
};

// The eight lanes' fragments of one step, as vectors.
struct ThinStep {
  __m256i index;  // in the clip (int32: views are at most 4096 x 4096)
  __m256 ok;      // all ones where the lane has this fragment
  __m256 t, depth01, coverage;
};

// frag(const ThinStep&) for both fragments of every step of the lanes
// (after Pad). Lanes a fragment is not in have ok clear; their other
// values are undefined.
template <class Frag>
void WalkThin8(const ThinLanes& l, Frag&& frag) {
  int most = 0;
  for (int i = 0; i < ThinLanes::kLanes; ++i) most = std::max(most, l.steps[i]);
  auto F = [](const float* p) { return _mm256_load_ps(p); };
  auto I = [](const int32_t* p) { return _mm256_load_si256(reinterpret_cast<const __m256i*>(p)); };
  const __m256 aM = F(l.aM), aN = F(l.aN), dN = F(l.dN), inv_dM = F(l.inv_dM), k = F(l.k);
  const __m256 za = F(l.za), dz = F(l.dz), n_lo = F(l.n_lo), n_hi = F(l.n_hi);
  const __m256i m0 = I(l.m0), steps = I(l.steps), cM0 = I(l.cM0), cN0 = I(l.cN0), cN1 = I(l.cN1);
  const __m256i strideM = I(l.strideM), strideN = I(l.strideN);
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f), half = _mm256_set1_ps(0.5f);
  const __m256i ione = _mm256_set1_epi32(1);
  auto as_float = [](__m256i m) { return _mm256_castsi256_ps(m); };
  ThinStep s;
  for (int j = 0; j < most; ++j) {
    const __m256i jv = _mm256_set1_epi32(j);
    const __m256i m = _mm256_add_epi32(m0, jv);
    const __m256i active = _mm256_cmpgt_epi32(steps, jv);
    s.t =
        Clamp8(_mm256_mul_ps(_mm256_sub_ps(_mm256_add_ps(_mm256_cvtepi32_ps(m), half), aM), inv_dM),
               zero, one);
    const __m256 v =
        Clamp8(_mm256_sub_ps(_mm256_add_ps(aN, _mm256_mul_ps(dN, s.t)), half), n_lo, n_hi);
    __m256i n = _mm256_cvttps_epi32(v);
    n = _mm256_add_epi32(n,
                         _mm256_castps_si256(_mm256_cmp_ps(_mm256_cvtepi32_ps(n), v, _CMP_GT_OQ)));
    const __m256 f = _mm256_sub_ps(v, _mm256_cvtepi32_ps(n));
    s.depth01 = _mm256_add_ps(_mm256_mul_ps(_mm256_add_ps(za, _mm256_mul_ps(dz, s.t)), half), half);
    const __m256i at = _mm256_mullo_epi32(_mm256_sub_epi32(m, cM0), strideM);
    // n in [cN0, cN1]: !(cN0 > n) and !(n > cN1).
    auto in_clip = [&](__m256i nn) {
      return _mm256_andnot_si256(
          _mm256_or_si256(_mm256_cmpgt_epi32(cN0, nn), _mm256_cmpgt_epi32(nn, cN1)), active);
    };
    s.index = _mm256_add_epi32(at, _mm256_mullo_epi32(_mm256_sub_epi32(n, cN0), strideN));
    s.ok = _mm256_and_ps(as_float(in_clip(n)), _mm256_cmp_ps(f, one, _CMP_LT_OQ));
    // std::min(1.0f, x) is x < 1 ? x : 1, as _mm256_min_ps(x, 1).
    s.coverage = _mm256_min_ps(_mm256_mul_ps(k, _mm256_sub_ps(one, f)), one);
    if (_mm256_movemask_ps(s.ok) != 0) frag(s);
    const __m256i n1 = _mm256_add_epi32(n, ione);
    s.index = _mm256_add_epi32(s.index, strideN);
    s.ok = _mm256_and_ps(as_float(in_clip(n1)), _mm256_cmp_ps(f, zero, _CMP_GT_OQ));
    s.coverage = _mm256_min_ps(_mm256_mul_ps(k, f), one);
    if (_mm256_movemask_ps(s.ok) != 0) frag(s);
  }
}

}  // namespace hairsim
#endif  // __AVX2__
