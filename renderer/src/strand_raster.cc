#include "strand_raster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "hairsim/sim/thread_pool.h"

namespace hairsim {
namespace {

using Vec3f = Eigen::Vector3f;

// A strand vertex in a view: window position (pixels), NDC depth and view
// depth; `ok` is false behind the eye (or not finite).
struct ViewVertex {
  float x, y, ndc_z, zview;
  bool ok;
};

// Eigen's order of a 3-vector dot product, x0 + (x1 + x2), so the vector
// loops below give the same bits as the Eigen expressions they replace.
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

// One strand's vertices in a view, an array per value so the projection is
// a vector loop.
struct StrandInView {
  std::vector<float> x, y, ndc_z, zview;
  std::vector<int32_t> ok;  // 0 behind the eye or not finite
  ViewVertex At(int i) const { return {x[i], y[i], ndc_z[i], zview[i], ok[i] != 0}; }
};

// Projects the n vertices p (3 floats each) into `out`.
void ProjectStrand(const StrandView& v, const float* __restrict p, int n, StrandInView* out) {
  for (auto* a : {&out->x, &out->y, &out->ndc_z, &out->zview}) a->resize(n);
  out->ok.resize(n);
  const Rows4 m(v.view_proj);
  const float fw = static_cast<float>(v.width), fh = static_cast<float>(v.height);
  const float v20 = v.view(2, 0), v21 = v.view(2, 1), v22 = v.view(2, 2), v23 = v.view(2, 3);
  float* __restrict x = out->x.data();
  float* __restrict y = out->y.data();
  float* __restrict z = out->ndc_z.data();
  float* __restrict zv = out->zview.data();
  int32_t* __restrict ok = out->ok.data();
  for (int i = 0; i < n; ++i) {
    const float px = p[3 * i], py = p[3 * i + 1], pz = p[3 * i + 2];
    float c[4];
    m.Apply(px, py, pz, c);
    constexpr float kMax = std::numeric_limits<float>::max();
    ok[i] = (c[3] > 1e-4f) & (std::abs(c[0]) <= kMax) & (std::abs(c[1]) <= kMax) &
            (std::abs(c[2]) <= kMax);  // & not &&: no branch in the vector loop
    x[i] = (c[0] / c[3] * 0.5f + 0.5f) * fw;
    y[i] = (c[1] / c[3] * 0.5f + 0.5f) * fh;
    z[i] = c[2] / c[3];
    zv[i] = -(Dot3(v20, v21, v22, px, py, pz) + v23);
  }
}

// Per pixel and thread chunk, Shade's exact sums of r, g, b, weight and
// optical depth.
constexpr int kSums = 5;

// Most splats of one segment into the opacity map (a degenerate projection
// must not run away).
constexpr int kMaxSplats = 4096;

// Inclusive range of integer pixel indices whose centres lie in
// [lo, hi], clamped to [0, size) (floats clamped first: no int overflow).
inline void PixelRange(float lo, float hi, int size, int* i0, int* i1) {
  // floor(x) for x > -2^14 as a truncation (std::floor and std::ceil are
  // library calls without SSE4.1, and this runs for every row of a walk).
  auto floor_of = [](double x) { return static_cast<int>(x + 16384.0) - 16384; };
  lo = std::clamp(lo, -2.0f, static_cast<float>(size) + 2.0f);
  hi = std::clamp(hi, -2.0f, static_cast<float>(size) + 2.0f);
  *i0 = std::max(0, -floor_of(0.5 - static_cast<double>(lo)));  // ceil(lo - 0.5)
  *i1 = std::min(size - 1, floor_of(static_cast<double>(hi) - 0.5));
}

// The segment walk of kStrandMain: every pixel centre within reach of the
// segment a-b (pixels), half-open along the strand so joints are drawn once;
// the same pixels and coverage, found by spans instead of tests. Lines run
// along the major axis M (at fixed minor coordinate N). On a line, t and
// the signed distance to the axis, sd, are linear in M: inside a strand a
// centre belongs to the segment when t is in [0, 1) and |sd| < reach, two
// intervals, and along the span t, sd and the depth change by constant
// steps. Round caps (a strand's end segments) test each centre of the
// |sd| < reach interval against the exact distance instead.
// frag(pixel index y * width + x, t, depth01, coverage); coverage may be 0,
// and then the fragment must add nothing.
template <class Frag>
void Walk(const StrandView& view, const ViewVertex& a, const ViewVertex& b, bool first, bool last,
          float hw, float cov_scale, Frag&& frag) {
  const float dx = b.x - a.x, dy = b.y - a.y;
  const bool major_x = std::abs(dx) >= std::abs(dy);
  const float aM = major_x ? a.x : a.y, aN = major_x ? a.y : a.x;
  const float dM = major_x ? dx : dy, dN = major_x ? dy : dx;
  if (std::abs(dM) < 1e-6f) return;  // a point: no length to cover
  const int sizeM = major_x ? view.width : view.height, sizeN = major_x ? view.height : view.width;
  const size_t strideM = major_x ? 1 : view.width, strideN = major_x ? view.width : 1;
  const float len2 = dM * dM + dN * dN, inv_len2 = 1.0f / len2, inv_len = std::sqrt(inv_len2);
  const float reach = hw + 0.5f, reach_len = reach / inv_len;
  const float inv_dM = 1.0f / dM;
  const float t_step = dM * inv_len2, sd_step = dN * inv_len;
  const float dz = b.ndc_z - a.ndc_z, d01_step = 0.5f * dz * t_step;
  // On line uN (offsets from a: uM = m + 0.5 - aM, uN = n + 0.5 - aN):
  // t in [0, 1) for uM in [t_lo, t_lo + t_width), t_lo linear in uN ...
  const float t_lo0 = inv_dM < 0.0f ? len2 * inv_dM : 0.0f, t_width = std::abs(len2 * inv_dM);
  const float t_lo_per_n = -dN * inv_dM;
  // ... and |sd| < reach for uM within sd_half of uN dM / dN.
  const bool sd_along_m = std::abs(dN) > 1e-6f;
  const float sd_per_n = sd_along_m ? dM / dN : 0.0f;
  const float sd_half = sd_along_m ? reach_len / std::abs(dN) : 0.0f;
  const float view_lo = 0.5f - aM, view_hi = static_cast<float>(sizeM) - 0.5f - aM;
  const float cap_lo = std::min(0.0f, dM) - reach, cap_hi = std::max(0.0f, dM) + reach;
  const float cs = cov_scale, cs_reach = cov_scale * reach;
  int n0, n1;
  PixelRange(std::min(aN, aN + dN) - reach, std::max(aN, aN + dN) + reach, sizeN, &n0, &n1);
  for (int n = n0; n <= n1; ++n) {
    const float uN = static_cast<float>(n) + 0.5f - aN;
    float lo = view_lo, hi = view_hi;
    if (sd_along_m) {
      const float c = uN * sd_per_n;
      lo = std::max(lo, c - sd_half), hi = std::min(hi, c + sd_half);
    } else if (std::abs(uN * dM) >= reach_len) {
      continue;
    }
    const bool caps = first || last;
    if (caps) {
      lo = std::max(lo, cap_lo), hi = std::min(hi, cap_hi);
    } else {
      const float e = uN * t_lo_per_n + t_lo0;
      lo = std::max(lo, e), hi = std::min(hi, e + t_width);
    }
    if (!(lo <= hi)) continue;
    // Centres m + 0.5 - aM in [lo, hi], within the view: 0 <= m0 <= m1 < sizeM.
    const float first_m = lo + aM - 0.5f, last_m = hi + aM - 0.5f;
    int m0 = static_cast<int>(first_m);
    m0 += static_cast<float>(m0) < first_m;   // ceil
    const int m1 = static_cast<int>(last_m);  // floor
    const float uM = static_cast<float>(m0) + 0.5f - aM;
    float t = (uM * dM + uN * dN) * inv_len2;
    size_t idx = static_cast<size_t>(n) * strideN + static_cast<size_t>(m0) * strideM;
    if (caps) {
      for (int m = m0; m <= m1; ++m, idx += strideM, t += t_step) {
        if ((t < 0.0f && !first) || (t >= 1.0f && !last)) continue;
        const float tc = std::clamp(t, 0.0f, 1.0f);
        const float eM = static_cast<float>(m) + 0.5f - aM - dM * tc, eN = uN - dN * tc;
        const float coverage = std::min(1.0f, reach - std::sqrt(eM * eM + eN * eN));
        if (coverage > 0.0f) frag(idx, tc, (a.ndc_z + dz * tc) * 0.5f + 0.5f, coverage * cs);
      }
      continue;
    }
    float sd = (uM * dN - uN * dM) * inv_len;
    float d01 = (a.ndc_z + dz * t) * 0.5f + 0.5f;
    for (int m = m0; m <= m1; ++m, idx += strideM, t += t_step, sd += sd_step, d01 += d01_step)
      frag(idx, t, d01, std::max(0.0f, std::min(cs, cs_reach - cs * std::abs(sd))));
  }
}

// Calls seg(strand, i, a, b, hw, cov_scale) for every segment i of the
// strands of [s0, s1) the view draws (radius > 0) that is in front of the
// eye and within reach of the view; per strand the vertices are projected
// once. hw: half width in pixels (at least half a pixel), cov_scale: the
// opacity of strands thinner than that.
template <class Segment>
void ForEachSegment(const StrandGeometry& g, const StrandView& view, int s0, int s1,
                    Segment&& seg) {
  const int vps = g.verts_per_strand;
  StrandInView vv;
  for (int s = s0; s < s1; ++s) {
    const float radius = view.radius[s];
    if (!(radius > 0.0f)) continue;  // left out by the level of detail
    const size_t base = static_cast<size_t>(s) * vps;
    ProjectStrand(view, &g.position[3 * base], vps, &vv);
    for (int i = 0; i + 1 < vps; ++i) {
      const ViewVertex a = vv.At(i), b = vv.At(i + 1);
      if (!a.ok || !b.ok) continue;
      if (a.ndc_z < -1.0f && b.ndc_z < -1.0f) continue;
      const float zmid = std::max(0.5f * (a.zview + b.zview), 1e-3f);
      const float width_px =
          2.0f * radius * view.width_scale * (view.ortho ? view.px_per_m : view.px_per_m / zmid);
      const float hw = std::max(0.5f, 0.5f * width_px), cov_scale = std::min(1.0f, width_px);
      // Off the view: no pixel centre within reach (and no splat texel).
      const float reach = hw + 0.5f, w = static_cast<float>(view.width);
      const float h = static_cast<float>(view.height);
      if (std::max(a.x, b.x) + reach < 0.0f || std::min(a.x, b.x) - reach > w ||
          std::max(a.y, b.y) + reach < 0.0f || std::min(a.y, b.y) - reach > h)
        continue;
      seg(s, i, a, b, hw, cov_scale);
    }
  }
}

// Tables for the two transcendental functions of the shading pass (optical
// depth per fragment, depth weight per vertex), linear between entries
// (relative error below 1e-5, far below the 1/4096 and 2^-20 steps the sums
// are quantised to).
struct FragmentTables {
  static constexpr int kWeightSteps = 1024;  // over x in [0, 8]
  static constexpr float kAlphaTop = 0.96f;  // the table ends here; above it, std::log
  static constexpr int kAlphaSteps = 4096;
  std::array<float, kWeightSteps + 2> weight;  // max(exp(-x), 1e-3)
  std::array<float, kAlphaSteps + 2> od;       // -log(1 - alpha) * 4096
  FragmentTables() {
    for (int k = 0; k <= kWeightSteps + 1; ++k)
      weight[k] = std::max(std::exp(-8.0f * k / kWeightSteps), 1e-3f);
    for (int k = 0; k <= kAlphaSteps + 1; ++k)
      od[k] = -std::log(1.0f - std::min(kAlphaTop * k / kAlphaSteps, 0.999f)) * 4096.0f;
  }
  float Weight(float x) const {
    if (x >= 8.0f) return 1e-3f;
    const float u = x * (kWeightSteps / 8.0f);
    const int k = static_cast<int>(u);
    return weight[k] + (weight[k + 1] - weight[k]) * (u - static_cast<float>(k));
  }
  float OpticalDepth(float alpha) const {
    if (alpha >= kAlphaTop) return -std::log(1.0f - std::min(alpha, 0.999f)) * 4096.0f;
    const float u = alpha * (kAlphaSteps / kAlphaTop);
    const int k = static_cast<int>(u);
    return od[k] + (od[k + 1] - od[k]) * (u - static_cast<float>(k));
  }
};

const FragmentTables& Tables() {
  static const FragmentTables t;  // constant tables, built once
  return t;
}

// kShadowLookup's Shadow(): transmittance of the hair in front of p along
// the light, times the body's own shadow.
// (nx, ny, nz): the point in the light's window coordinates, [0, 1]^3
// inside its view (LightCoords).
float ShadowAt(const StrandShadow& sh, float nx, float ny, float nz, float bias) {
  if (!(nx >= 0.0f && ny >= 0.0f && nx <= 1.0f && ny <= 1.0f)) return 1.0f;
  const int size = sh.size, slices = sh.slices;
  const float fs = static_cast<float>(size);
  // Floors below are truncations of numbers >= -1 (std::floor is a library
  // call without SSE4.1).
  const int bx = std::min(static_cast<int>(nx * fs), size - 1);
  const int by = std::min(static_cast<int>(ny * fs), size - 1);
  const float lit = nz - bias > sh.body_depth[by * size + bx] ? 0.0f : 1.0f;
  const float s =
      std::clamp(nz * static_cast<float>(slices) - 0.5f, 0.0f, static_cast<float>(slices) - 1.0f);
  const int k = static_cast<int>(s);
  const float fk = s - static_cast<float>(k);
  auto opacity_at = [&](int tx, int ty) {
    tx = std::clamp(tx, 0, size - 1);
    ty = std::clamp(ty, 0, size - 1);
    const uint32_t* o = sh.opacity + (static_cast<size_t>(ty) * size + tx) * slices;
    const float before = k > 0 ? static_cast<float>(o[k - 1]) : 0.0f;
    return before + (static_cast<float>(o[k]) - before) * fk;
  };
  const float stx = nx * fs - 0.5f, sty = ny * fs - 0.5f;
  const int tx = static_cast<int>(stx + 1.0f) - 1, ty = static_cast<int>(sty + 1.0f) - 1;
  const float fx = stx - static_cast<float>(tx), fy = sty - static_cast<float>(ty);
  const float o00 = opacity_at(tx, ty), o10 = opacity_at(tx + 1, ty);
  const float o01 = opacity_at(tx, ty + 1), o11 = opacity_at(tx + 1, ty + 1);
  const float top = o00 + (o10 - o00) * fx, bottom = o01 + (o11 - o01) * fx;
  return lit * std::exp(-(top + (bottom - top) * fy) / 1024.0f);  // kappa = 1
}

// The light on one strand: kHairShade's Radiance() at every vertex, split
// as io = min(lit0 + lit1 * shadow, 4) so both segments sharing a vertex
// reuse it with their own shadow, and the segment middles in the light's
// view for the shadow lookup. The tangent is the central difference of the
// vertex's neighbours (the ends: one-sided). Vector loops over the strand
// (pow, skipped off the highlight, in a scalar loop of its own), doing the
// arithmetic of the per-vertex Eigen code they replaced operation for
// operation (the same image byte for byte; the hair pass ~15% faster).
class StrandLighting {
 public:
  void Compute(const StrandShadeInputs& in, const Vec3f& L, const StrandGeometry& g, int strand);
  // Transmittance at the middle of segment k (one lookup per segment, as
  // kHairShade).
  float Shadow(const StrandShadow& sh, int k) const {
    return sh.enabled ? ShadowAt(sh, nx_[k], ny_[k], nz_[k], 0.004f) : 1.0f;
  }
  Vec3f Shadowed(int k, float shadow) const {
    return Vec3f(std::min(lit0_[0][k] + lit1_[0][k] * shadow, 4.0f),
                 std::min(lit0_[1][k] + lit1_[1][k] * shadow, 4.0f),
                 std::min(lit0_[2][k] + lit1_[2][k] * shadow, 4.0f));
  }

 private:
  std::vector<float> lit0_[3], lit1_[3];
  std::vector<float> p_[3], d_[3];  // positions, unnormalised tangents
  std::vector<float> base_, s_, fa_, ks_, dark_, sin_l_, spec_;
  std::vector<float> nx_, ny_, nz_;  // segment middles from the light
};

// The vector loops of StrandLighting::Compute, on plain arrays (GCC
// vectorises them only as functions of restrict pointers).
struct RadianceLoopIn {
  const float *px, *py, *pz, *wet, *dx, *dy, *dz;  // positions, wetness, tangents
  float ex, ey, ez, lx, ly, lz;                    // eye, light direction
  double s_dry, s_wet, fa_dry, fa_wet, ks_dry, ks_wet;
  float wd;  // wet darkening
};

void RadianceTerms(const RadianceLoopIn& in, int n, float* __restrict base, float* __restrict s,
                   float* __restrict fa, float* __restrict ks, float* __restrict dark,
                   float* __restrict sin_l) {
  const float* __restrict px = in.px, * __restrict py = in.py, * __restrict pz = in.pz;
  const float* __restrict wet = in.wet;
  const float* __restrict dx = in.dx, * __restrict dy = in.dy, * __restrict dz = in.dz;
  for (int k = 0; k < n; ++k) {
    // T = (next - prev + 1e-9).normalized(), V = (eye - p).normalized().
    float tx = dx[k] + 1e-9f, ty = dy[k] + 1e-9f, tz = dz[k] + 1e-9f;
    const float tn2 = Dot3(tx, ty, tz, tx, ty, tz);
    const float tn = std::sqrt(tn2 > 0.0f ? tn2 : 1.0f);
    tx /= tn, ty /= tn, tz /= tn;
    float vx = in.ex - px[k], vy = in.ey - py[k], vz = in.ez - pz[k];
    const float vn2 = Dot3(vx, vy, vz, vx, vy, vz);
    const float vn = std::sqrt(vn2 > 0.0f ? vn2 : 1.0f);
    vx /= vn, vy /= vn, vz /= vn;
    const double f = wet[k];
    s[k] = static_cast<float>(in.s_dry + (in.s_wet - in.s_dry) * f);
    fa[k] = static_cast<float>(in.fa_dry + (in.fa_wet - in.fa_dry) * f);
    ks[k] = static_cast<float>(in.ks_dry + (in.ks_wet - in.ks_dry) * f);
    dark[k] = 1.0f - in.wd * wet[k];
    const float tl = Dot3(tx, ty, tz, in.lx, in.ly, in.lz), tv = Dot3(tx, ty, tz, vx, vy, vz);
    sin_l[k] = std::sqrt(std::max(0.0f, 1.0f - tl * tl));
    const float sin_v = std::sqrt(std::max(0.0f, 1.0f - tv * tv));
    base[k] = sin_l[k] * sin_v - tl * tv;
  }
}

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

void RadianceLit(int n, float albedo, float amb, float kd, float lc, const float* __restrict fa,
                 const float* __restrict ks, const float* __restrict dark,
                 const float* __restrict sin_l, const float* __restrict spec,
                 float* __restrict lit0, float* __restrict lit1) {
  for (int k = 0; k < n; ++k) {
    const float ka = albedo * dark[k];
    lit0[k] = (1.0f - fa[k]) * ka * amb * 0.4f;
    lit1[k] =
        (1.0f - fa[k]) * ka * amb * 0.6f + fa[k] * (kd * ka * sin_l[k] + ks[k] * spec[k]) * lc;
  }
}

void StrandLighting::Compute(const StrandShadeInputs& in, const Vec3f& L, const StrandGeometry& g,
                             int strand) {
  const int n = g.verts_per_strand;
  for (auto* v : {&p_[0], &p_[1], &p_[2], &d_[0], &d_[1], &d_[2], &base_, &s_, &fa_, &ks_, &dark_,
                  &sin_l_, &spec_, &nx_, &ny_, &nz_})
    v->resize(n);
  for (int c = 0; c < 3; ++c) lit0_[c].resize(n), lit1_[c].resize(n);
  const size_t first = static_cast<size_t>(strand) * n;
  const float* p = &g.position[3 * first];
  for (int c = 0; c < 3; ++c) {
    float* d = d_[c].data();
    for (int k = 0; k < n; ++k) p_[c][k] = p[3 * k + c];
    d[0] = p[3 + c] - p[c];
    for (int k = 1; k + 1 < n; ++k) d[k] = p[3 * (k + 1) + c] - p[3 * (k - 1) + c];
    d[n - 1] = p[3 * (n - 1) + c] - p[3 * (n - 2) + c];
  }
  const HairShading& sh = in.shading;
  const RadianceLoopIn loop{p_[0].data(),
                            p_[1].data(),
                            p_[2].data(),
                            &g.wetness[first],
                            d_[0].data(),
                            d_[1].data(),
                            d_[2].data(),
                            static_cast<float>(in.eye.x()),
                            static_cast<float>(in.eye.y()),
                            static_cast<float>(in.eye.z()),
                            L.x(),
                            L.y(),
                            L.z(),
                            sh.shininess_dry,
                            sh.shininess_wet,
                            sh.fa_dry,
                            sh.fa_wet,
                            sh.ks_dry,
                            sh.ks_wet,
                            static_cast<float>(sh.wet_darkening)};
  RadianceTerms(loop, n, base_.data(), s_.data(), fa_.data(), ks_.data(), dark_.data(),
                sin_l_.data());
  // base^s < 1e-6 when (1 - base) s > 13.8 (ln base <= base - 1): most
  // vertices are off the highlight, and pow is the costliest call here.
  for (int k = 0; k < n; ++k)
    spec_[k] = (1.0f - base_[k]) * s_[k] < 13.8f ? std::pow(std::max(base_[k], 0.0f), s_[k]) : 0.0f;
  for (int c = 0; c < 3; ++c)
    RadianceLit(n, g.color[3 * strand + c], static_cast<float>(in.ambient),
                static_cast<float>(sh.kd), static_cast<float>(in.light_color[c]), fa_.data(),
                ks_.data(), dark_.data(), sin_l_.data(), spec_.data(), lit0_[c].data(),
                lit1_[c].data());
  if (in.shadow.enabled)
    LightCoords(in.shadow.light_view_proj, n - 1, p_[0].data(), p_[1].data(), p_[2].data(),
                nx_.data(), ny_.data(), nz_.data());
}

// Segments the body hides whole are skipped before any work: the farthest
// body depth of every 8x8-pixel tile, and a segment whose nearest end is
// behind it on every tile of its band would have every fragment rejected
// by the fragment's own depth test (a fifth of figure 5's fragments).
class BodyOccluder {
 public:
  BodyOccluder(const float* depth, int width, int height, std::vector<float>* tiles)
      : tiles_x_((width + kTile - 1) / kTile), tiles_y_((height + kTile - 1) / kTile) {
    tiles->assign(static_cast<size_t>(tiles_x_) * tiles_y_, 0.0f);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        float& m = (*tiles)[(y / kTile) * tiles_x_ + x / kTile];
        m = std::max(m, depth[static_cast<size_t>(y) * width + x]);
      }
    tile_max_ = tiles->data();
  }
  bool Hides(const ViewVertex& a, const ViewVertex& b, float reach) const {
    // Depth is linear along the segment: its nearest point is an end.
    const float nearest = std::min(a.ndc_z, b.ndc_z) * 0.5f + 0.5f;
    int x0, x1, y0, y1;
    PixelRange(std::min(a.x, b.x) - reach, std::max(a.x, b.x) + reach, tiles_x_ * kTile, &x0, &x1);
    PixelRange(std::min(a.y, b.y) - reach, std::max(a.y, b.y) + reach, tiles_y_ * kTile, &y0, &y1);
    if (x0 > x1 || y0 > y1) return false;
    for (int ty = y0 / kTile; ty <= y1 / kTile; ++ty)
      for (int tx = x0 / kTile; tx <= x1 / kTile; ++tx)
        if (!(nearest > tile_max_[ty * tiles_x_ + tx])) return false;
    return true;
  }

 private:
  static constexpr int kTile = 8;
  int tiles_x_, tiles_y_;
  const float* tile_max_ = nullptr;
};

}  // namespace

StrandRaster::StrandRaster(int threads) : pool_(std::make_unique<ThreadPool>(threads)) {}
StrandRaster::~StrandRaster() = default;

template <typename Fn>
void StrandRaster::ForEachStrandBlock(int strands, size_t words, Fn&& fn) {
  scratch_.resize(pool_->threads());
  for (auto& s : scratch_) s.clear();  // a thread that takes no block adds nothing
  // Blocks of 64 strands: ~150 for figure 5.
  ParallelForBlocks(pool_.get(), strands, 64, [&](int s0, int s1, int thread) {
    std::vector<uint32_t>& sums = scratch_[thread];
    if (sums.empty()) sums.assign(words, 0u);
    fn(s0, s1, thread, sums.data());
  });
}

std::vector<const uint32_t*> StrandRaster::FilledScratch() const {
  std::vector<const uint32_t*> filled;
  for (const auto& s : scratch_)
    if (!s.empty()) filled.push_back(s.data());
  return filled;
}

void StrandRaster::Opacity(const StrandGeometry& g, const StrandView& light, const HairShading& sh,
                           int slices, std::vector<uint32_t>* out) {
  const size_t texels = static_cast<size_t>(light.width) * light.height;
  const size_t words = texels * slices;
  const float alpha_dry = static_cast<float>(sh.alpha_dry);
  const float alpha_wet = static_cast<float>(sh.alpha_wet);
  const float fslices = static_cast<float>(slices);
  const float fw = static_cast<float>(light.width), fh = static_cast<float>(light.height);
  ForEachStrandBlock(g.strand_count, words, [&](int s0, int s1, int, uint32_t* o) {
    ForEachSegment(
        g, light, s0, s1,
        [&](int s, int i, const ViewVertex& a, const ViewVertex& b, float hw, float cov_scale) {
          const size_t v0 = static_cast<size_t>(s) * g.verts_per_strand + i;
          const float w0 = g.wetness[v0], w1 = g.wetness[v0 + 1];
          // kOpacity's SplatSegment: samples at most a pixel apart, each
          // splatting its share of the segment's opacity (alpha * width *
          // length, what the walk's coverage adds up to) bilinearly.
          const float dx = b.x - a.x, dy = b.y - a.y;
          const float len = std::min(std::sqrt(dx * dx + dy * dy), static_cast<float>(kMaxSplats));
          int n = static_cast<int>(len);
          n = std::max(1, n + (static_cast<float>(n) < len));  // ceil (not a library call)
          const float inv_n = 1.0f / static_cast<float>(n);
          const float mass = 2.0f * hw * cov_scale * std::max(len, 1e-3f) * inv_n * 1024.0f;
          for (int j = 0; j < n; ++j) {
            const float t = (static_cast<float>(j) + 0.5f) * inv_n;
            const float f = w0 + (w1 - w0) * t;
            const float m = (alpha_dry + (alpha_wet - alpha_dry) * f) * mass;
            const float depth01 = (a.ndc_z + (b.ndc_z - a.ndc_z) * t) * 0.5f + 0.5f;
            const int k = std::clamp(static_cast<int>(depth01 * fslices), 0, slices - 1);
            const float px = a.x + dx * t - 0.5f, py = a.y + dy * t - 0.5f;
            if (!(px > -1.0f && py > -1.0f && px < fw && py < fh)) continue;
            const int ix = static_cast<int>(px + 1.0f) - 1, iy = static_cast<int>(py + 1.0f) - 1;
            const float fx = px - static_cast<float>(ix), fy = py - static_cast<float>(iy);
            const float weight[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
            // Index of the (ix, iy) texel in slice k; ix or iy may be -1.
            const ptrdiff_t at = static_cast<ptrdiff_t>(k) * static_cast<ptrdiff_t>(texels) +
                                 static_cast<ptrdiff_t>(iy) * light.width + ix;
            const ptrdiff_t offset[4] = {at, at + 1, at + light.width, at + light.width + 1};
            if (ix >= 0 && iy >= 0 && ix + 1 < light.width && iy + 1 < light.height) {
              for (int c = 0; c < 4; ++c)
                o[offset[c]] += static_cast<uint32_t>(m * weight[c] + 0.5f);
            } else {
              for (int c = 0; c < 4; ++c) {
                const int x = ix + (c & 1), y = iy + (c >> 1);
                if (x >= 0 && y >= 0 && x < light.width && y < light.height)
                  o[offset[c]] += static_cast<uint32_t>(m * weight[c] + 0.5f);
              }
            }
          }
        });
  });
  // Sum the chunks and run the prefix along each texel's slices, from the
  // chunks' slice-major layout (the four texels of a splat share one or two
  // cache lines) into the shaders' texel-major one. A block of 16 texels at
  // a time: each slice of a block is one cache line of every chunk, read in
  // order (texel by texel, the reads strode 256 KB from slice to slice).
  out->resize(words);
  constexpr int kBlock = 16;
  const std::vector<const uint32_t*> chunks = FilledScratch();
  const int blocks = static_cast<int>((texels + kBlock - 1) / kBlock);
  ParallelFor(pool_.get(), blocks, [&](int b0, int b1, int) {
    for (int blk = b0; blk < b1; ++blk) {
      const size_t t0 = static_cast<size_t>(blk) * kBlock;
      const int nt = static_cast<int>(std::min<size_t>(kBlock, texels - t0));
      uint32_t sum[kBlock] = {};
      for (int k = 0; k < slices; ++k) {
        const size_t row = static_cast<size_t>(k) * texels + t0;
        for (const uint32_t* c : chunks)
          for (int j = 0; j < nt; ++j) sum[j] += c[row + j];
        for (int j = 0; j < nt; ++j) (*out)[(t0 + j) * slices + k] = sum[j];
      }
    }
  });
}

void StrandRaster::Shade(const StrandGeometry& g, const StrandView& camera,
                         const StrandShadeInputs& in) {
  const size_t npix = static_cast<size_t>(camera.width) * camera.height;
  const HairShading& sh = in.shading;
  const float alpha_dry = static_cast<float>(sh.alpha_dry);
  const float alpha_wet = static_cast<float>(sh.alpha_wet);
  const float zref = static_cast<float>(in.zref), inv_layer = static_cast<float>(1.0 / in.layer);
  const Vec3f L = in.light_dir.normalized().cast<float>();
  const FragmentTables& tables = Tables();
  const int vps = g.verts_per_strand;
  const BodyOccluder occluder(in.body_depth, camera.width, camera.height, &body_tiles_);
  std::vector<StrandLighting> lighting(pool_->threads());
  ForEachStrandBlock(g.strand_count, npix * kSums, [&](int s0, int s1, int thread, uint32_t* acc) {
    StrandLighting& rad = lighting[thread];
    int radiance_strand = -1;
    ForEachSegment(
        g, camera, s0, s1,
        [&](int s, int i, const ViewVertex& a, const ViewVertex& b, float hw, float cov_scale) {
          if (occluder.Hides(a, b, hw + 0.5f)) return;
          const size_t base = static_cast<size_t>(s) * vps;
          // Radiance at all the strand's vertices once one of its segments
          // is drawn.
          if (radiance_strand != s) {
            radiance_strand = s;
            rad.Compute(in, L, g, s);
          }
          // One shadow lookup per segment, at its middle (as kHairShade).
          const float shadow = rad.Shadow(in.shadow, i);
          const Vec3f io0 = rad.Shadowed(i, shadow), io1 = rad.Shadowed(i + 1, shadow);
          // Along the segment alpha and the depth weight are interpolated
          // between their values at the ends (kHairShade does the same).
          const float alpha0 = alpha_dry + (alpha_wet - alpha_dry) * g.wetness[base + i];
          const float alpha1 = alpha_dry + (alpha_wet - alpha_dry) * g.wetness[base + i + 1];
          const float weight0 = tables.Weight(std::max(0.0f, a.zview - zref) * inv_layer);
          const float weight1 = tables.Weight(std::max(0.0f, b.zview - zref) * inv_layer);
          Walk(camera, a, b, i == 0, i + 2 == vps, hw, cov_scale,
               [&](size_t idx, float t, float depth01, float cov) {
                 if (depth01 > in.body_depth[idx]) return;
                 const float alpha = (alpha0 + (alpha1 - alpha0) * t) * cov;
                 const float w = alpha * (weight0 + (weight1 - weight0) * t) * 1048576.0f;
                 // Each sum below 2^23 per fragment: int32 conversions (one
                 // instruction each, unlike float to uint32 without AVX-512).
                 const float sum[4] = {w * (io0.x() + (io1.x() - io0.x()) * t),
                                       w * (io0.y() + (io1.y() - io0.y()) * t),
                                       w * (io0.z() + (io1.z() - io0.z()) * t), w / 16.0f + 0.5f};
                 uint32_t* p = acc + idx * kSums;
                 for (int k = 0; k < 4; ++k)
                   p[k] += static_cast<uint32_t>(static_cast<int32_t>(sum[k]));
                 p[4] += static_cast<uint32_t>(static_cast<int32_t>(tables.OpticalDepth(alpha)));
               });
        });
  });
}

namespace {

// kComposite's ToSrgb(c) * 255 + 0.5, truncated, for linear c: the code q
// is the number of thresholds[1..255] at or below c (the formula is
// monotone), found from a 4096-bin table of the code at each bin's start
// and at most one step up (a bin spans less than one code: the steepest
// part, 12.92 * 255 per unit, is 0.8 codes a bin).
class SrgbEncoder {
 public:
  SrgbEncoder() {
    auto code = [](float c) {
      c = std::clamp(c, 0.0f, 1.0f);
      const float e = c < 0.0031308f ? c * 12.92f : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
      return static_cast<int>(e * 255.0f + 0.5f);
    };
    threshold_[0] = -1e30f;
    for (int q = 1; q < 256; ++q) {  // the least float with code(c) >= q
      float lo = 0.0f, hi = 1.0f;
      for (int i = 0; i < 40; ++i) {
        const float mid = 0.5f * (lo + hi);
        (code(mid) >= q ? hi : lo) = mid;
      }
      threshold_[q] = hi;
    }
    threshold_[256] = 1e30f;
    for (int b = 0; b <= kBins; ++b) {
      const float c = static_cast<float>(b) / kBins;
      int q = 0;
      while (q < 255 && threshold_[q + 1] <= c) ++q;
      bin_code_[b] = static_cast<uint8_t>(q);
    }
  }
  uint8_t operator()(float c) const {
    if (!(c > 0.0f)) return 0;  // and NaN, as clamp leaves it to the GPU
    if (c >= 1.0f) return 255;
    int q = bin_code_[static_cast<int>(c * kBins)];
    q += threshold_[q + 1] <= c;
    return static_cast<uint8_t>(q);
  }

 private:
  static constexpr int kBins = 4096;
  float threshold_[257];
  uint8_t bin_code_[kBins + 1];
};

}  // namespace

void StrandRaster::Composite(const float* body_rgba, const Vec3& background, int width, int height,
                             uint8_t* out) {
  static const SrgbEncoder encode;  // a constant table, built once
  const std::vector<const uint32_t*> chunks = FilledScratch();
  const Vec3f bg = background.cast<float>();
  // Rows in blocks of 16 (hair pixels cost more than bare ones).
  ParallelForBlocks(pool_.get(), height, 16, [&](int y0, int y1, int) {
    for (int y = y0; y < y1; ++y)
      for (int x = 0; x < width; ++x) {
        const size_t p = static_cast<size_t>(y) * width + x;
        uint32_t sum[kSums] = {};
        for (const uint32_t* c : chunks)
          for (int k = 0; k < kSums; ++k) sum[k] += c[p * kSums + k];
        const float* body = body_rgba + 4 * p;
        uint8_t* o = out + 4 * (static_cast<size_t>(height - 1 - y) * width + x);
        o[3] = 255;
        float under[3];
        for (int k = 0; k < 3; ++k) under[k] = bg[k] * (1.0f - body[3]) + body[k];  // premultiplied
        if ((sum[3] | sum[4]) == 0) {  // no hair here (most pixels): body and background
          for (int k = 0; k < 3; ++k) o[k] = encode(under[k]);
          continue;
        }
        const float w = 16.0f * static_cast<float>(sum[3]), od = static_cast<float>(sum[4]);
        const float trans = std::exp(-od / 4096.0f);
        for (int k = 0; k < 3; ++k) {
          const float hair = w > 0.0f ? static_cast<float>(sum[k]) / w : 0.0f;
          o[k] = encode(hair * (1.0f - trans) + under[k] * trans);
        }
      }
  });
}

}  // namespace hairsim
