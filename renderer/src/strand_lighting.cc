#include "strand_lighting.h"

#include "float_math.h"

#include "strand_walk8.h"  // Clamp8 where the build has AVX2

namespace hairsim {
namespace {

// The middles of the n segments of vertices (x, y, z) in the light's window
// coordinates.
void LightCoords(const Eigen::Matrix4f& light_view_proj, int n, const float* __restrict x,
                 const float* __restrict y, const float* __restrict z, float* __restrict nx,
                 float* __restrict ny, float* __restrict nz) {
  const Rows4 m(light_view_proj);
  for (int k = 0; k < n; ++k) {
    const float px = 0.5f * (x[k] + x[k + 1]), py = 0.5f * (y[k] + y[k + 1]);
    const float pz = 0.5f * (z[k] + z[k + 1]);
    float c[4];
    m.Apply(px, py, pz, c);
    const float inv_w = 0.5f / c[3];
    nx[k] = c[0] * inv_w + 0.5f, ny[k] = c[1] * inv_w + 0.5f, nz[k] = c[2] * inv_w + 0.5f;
  }
}

#if HAIRSIM_THIN_LANES
// SegmentShadow at eight points as AVX2 lanes, the same operations in the
// same order lane by lane (the exp, a library call, per lane): the same
// bits. Opacity words are read as int32: they stay far below 2^31 (an
// optical depth of 2^21).
void SegmentShadows8(const StrandShadow& sh, const float* nx, const float* ny, const float* nz,
                     const float* bx, const float* by, const float* bz, float* out) {
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  const __m256 half = _mm256_set1_ps(0.5f);
  auto inside = [&](__m256 x, __m256 y) {  // x, y in [0, 1] (false for NaN)
    return _mm256_and_ps(
        _mm256_and_ps(_mm256_cmp_ps(x, zero, _CMP_GE_OQ), _mm256_cmp_ps(y, zero, _CMP_GE_OQ)),
        _mm256_and_ps(_mm256_cmp_ps(x, one, _CMP_LE_OQ), _mm256_cmp_ps(y, one, _CMP_LE_OQ)));
  };
  auto fl = [](__m256i v) { return _mm256_cvtepi32_ps(v); };
  // The hair's transmittance, but for the exp (HairTransmittanceAt).
  const __m256 x = _mm256_loadu_ps(nx), y = _mm256_loadu_ps(ny), z = _mm256_loadu_ps(nz);
  const __m256 in_map = inside(x, y);
  const float fs = static_cast<float>(sh.size), fslices = static_cast<float>(sh.slices);
  const __m256 sl = Clamp8(_mm256_sub_ps(_mm256_mul_ps(z, _mm256_set1_ps(fslices)), half), zero,
                           _mm256_set1_ps(fslices - 1.0f));
  const __m256i k = _mm256_cvttps_epi32(sl);
  const __m256 fk = _mm256_sub_ps(sl, fl(k));
  const __m256 stx = _mm256_sub_ps(_mm256_mul_ps(x, _mm256_set1_ps(fs)), half);
  const __m256 sty = _mm256_sub_ps(_mm256_mul_ps(y, _mm256_set1_ps(fs)), half);
  const __m256i ione = _mm256_set1_epi32(1);
  const __m256i tx = _mm256_sub_epi32(_mm256_cvttps_epi32(_mm256_add_ps(stx, one)), ione);
  const __m256i ty = _mm256_sub_epi32(_mm256_cvttps_epi32(_mm256_add_ps(sty, one)), ione);
  const __m256 fx = _mm256_sub_ps(stx, fl(tx)), fy = _mm256_sub_ps(sty, fl(ty));
  const __m256i last = _mm256_set1_epi32(sh.size - 1), izero = _mm256_setzero_si256();
  auto clamp_texel = [&](__m256i t) { return _mm256_min_epi32(_mm256_max_epi32(t, izero), last); };
  const __m256i before_ok =
      _mm256_and_si256(_mm256_castps_si256(in_map), _mm256_cmpgt_epi32(k, izero));
  const int* o = reinterpret_cast<const int*>(sh.opacity);
  auto opacity_at = [&](__m256i txx, __m256i tyy) {
    const __m256i at = _mm256_add_epi32(
        _mm256_mullo_epi32(
            _mm256_add_epi32(_mm256_mullo_epi32(clamp_texel(tyy), _mm256_set1_epi32(sh.size)),
                             clamp_texel(txx)),
            _mm256_set1_epi32(sh.slices)),
        k);
    const __m256 ok_k =
        fl(_mm256_mask_i32gather_epi32(izero, o, at, _mm256_castps_si256(in_map), 4));
    const __m256 before = fl(_mm256_mask_i32gather_epi32(izero, o - 1, at, before_ok, 4));
    return _mm256_add_ps(before, _mm256_mul_ps(_mm256_sub_ps(ok_k, before), fk));
  };
  const __m256i tx1 = _mm256_add_epi32(tx, ione), ty1 = _mm256_add_epi32(ty, ione);
  const __m256 o00 = opacity_at(tx, ty), o10 = opacity_at(tx1, ty);
  const __m256 o01 = opacity_at(tx, ty1), o11 = opacity_at(tx1, ty1);
  const __m256 top = _mm256_add_ps(o00, _mm256_mul_ps(_mm256_sub_ps(o10, o00), fx));
  const __m256 bottom = _mm256_add_ps(o01, _mm256_mul_ps(_mm256_sub_ps(o11, o01), fx));
  const __m256 arg = _mm256_div_ps(
      _mm256_sub_ps(zero, _mm256_add_ps(top, _mm256_mul_ps(_mm256_sub_ps(bottom, top), fy))),
      _mm256_set1_ps(1024.0f));
  // The body's shadow (BodyLitAt).
  const __m256 bxv = _mm256_loadu_ps(bx), byv = _mm256_loadu_ps(by), bzv = _mm256_loadu_ps(bz);
  const __m256 in_body = inside(bxv, byv);
  const float fb = static_cast<float>(sh.body_size);
  const __m256i blast = _mm256_set1_epi32(sh.body_size - 1);
  const __m256i bxi =
      _mm256_min_epi32(_mm256_cvttps_epi32(_mm256_mul_ps(bxv, _mm256_set1_ps(fb))), blast);
  const __m256i byi =
      _mm256_min_epi32(_mm256_cvttps_epi32(_mm256_mul_ps(byv, _mm256_set1_ps(fb))), blast);
  const __m256i bat =
      _mm256_add_epi32(_mm256_mullo_epi32(byi, _mm256_set1_epi32(sh.body_size)), bxi);
  const __m256 depth = _mm256_mask_i32gather_ps(zero, sh.body_depth, bat, in_body, 4);
  const __m256 behind = _mm256_and_ps(
      in_body,
      _mm256_cmp_ps(_mm256_sub_ps(bzv, _mm256_set1_ps(kBodyShadowBias)), depth, _CMP_GT_OQ));
  const __m256 lit = _mm256_andnot_ps(behind, one);  // 0 behind the body, else 1
  alignas(32) float a[8], l[8];
  _mm256_store_ps(a, arg);
  _mm256_store_ps(l, lit);
  const int m = _mm256_movemask_ps(in_map);
  for (int i = 0; i < 8; ++i) out[i] = l[i] * ((m >> i & 1) != 0 ? std::exp(a[i]) : 1.0f);
}
#endif

}  // namespace

void SegmentShadows(const StrandShadow& sh, int n, const float* nx, const float* ny,
                    const float* nz, const float* bx, const float* by, const float* bz,
                    float* out) {
  int k = 0;
#if HAIRSIM_THIN_LANES
  for (; k + 8 <= n; k += 8)
    SegmentShadows8(sh, nx + k, ny + k, nz + k, bx + k, by + k, bz + k, out + k);
#endif
  for (; k < n; ++k) out[k] = SegmentShadow(sh, nx[k], ny[k], nz[k], bx[k], by[k], bz[k]);
}

void StrandLighting::Compute(const StrandShadeInputs& in, const Eigen::Vector3f& light_dir,
                             const StrandGeometry& g, int strand) {
  const int n = g.verts_per_strand;
  for (auto* v : {&p_[0], &p_[1], &p_[2], &d_[0], &d_[1], &d_[2], &nx_, &ny_, &nz_, &bx_, &by_,
                  &bz_, &shadow_})
    v->resize(n);
  const size_t first = static_cast<size_t>(strand) * n;
  const float* p = &g.position[3 * first];
  for (int c = 0; c < 3; ++c) {
    float* d = d_[c].data();
    for (int k = 0; k < n; ++k) p_[c][k] = p[3 * k + c];
    d[0] = p[3 + c] - p[c];
    for (int k = 1; k + 1 < n; ++k) d[k] = p[3 * (k + 1) + c] - p[3 * (k - 1) + c];
    d[n - 1] = p[3 * (n - 1) + c] - p[3 * (n - 2) + c];
  }
  VertexRadiance::Inputs vin{
      p_[0].data(),
      p_[1].data(),
      p_[2].data(),
      &g.wetness[first],
      d_[0].data(),
      d_[1].data(),
      d_[2].data(),
      Eigen::Vector3f(g.color[3 * strand], g.color[3 * strand + 1], g.color[3 * strand + 2]),
      in.eye.cast<float>(),
      light_dir,
      in.light_color.cast<float>(),
      static_cast<float>(in.ambient)};
  radiance_.Compute(in.shading, vin, n);
  if (in.shadow.enabled) {
    LightCoords(in.shadow.light_view_proj, n - 1, p_[0].data(), p_[1].data(), p_[2].data(),
                nx_.data(), ny_.data(), nz_.data());
    LightCoords(in.shadow.body_light_view_proj, n - 1, p_[0].data(), p_[1].data(), p_[2].data(),
                bx_.data(), by_.data(), bz_.data());
    SegmentShadows(in.shadow, n - 1, nx_.data(), ny_.data(), nz_.data(), bx_.data(), by_.data(),
                   bz_.data(), shadow_.data());
  } else {
    std::fill(shadow_.begin(), shadow_.end(), 1.0f);
  }
}

std::vector<uint8_t> BodyRuns(const float* ambient, const float* direct, size_t npix) {
  std::vector<uint8_t> runs(PixelRuns(npix), 0);
  for (size_t p = 0; p < npix; ++p) {
    const float* a = ambient + 4 * p;
    const float* d = direct + 4 * p;
    const bool light = a[0] != 0.0f || a[1] != 0.0f || a[2] != 0.0f || a[3] != 0.0f ||
                       d[0] != 0.0f || d[1] != 0.0f || d[2] != 0.0f;
    runs[p >> kPixelRunShift] |= light ? 1 : 0;
  }
  return runs;
}

}  // namespace hairsim
