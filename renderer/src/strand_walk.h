// The strand walk of the C++ strand passes (the twin of kStrandCommon and
// kStrandMain in shaders.h): strands projected into a view a strand at a
// time, and every pixel centre within reach of each segment visited with
// its coverage, the same pixels and coverage as the compute shaders.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "float_math.h"
#include "strand_raster.h"

namespace hairsim {

// A strand vertex in a view: window position (pixels), NDC depth and view
// depth; `ok` is false behind the eye (or not finite).
struct ViewVertex {
  float x, y, ndc_z, zview;
  bool ok;
};

// One strand's vertices in a view, an array per value so the projection is
// a vector loop.
struct StrandInView {
  std::vector<float> x, y, ndc_z, zview;
  std::vector<int32_t> ok;  // 0 behind the eye or not finite
  ViewVertex At(int i) const { return {x[i], y[i], ndc_z[i], zview[i], ok[i] != 0}; }
};

// Projects the n vertices p (3 floats each) into `out`.
inline void ProjectStrand(const StrandView& v, const float* __restrict p, int n,
                          StrandInView* out) {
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
    // & of ints, not &&: no branch in the vector loop.
    ok[i] = static_cast<int32_t>(c[3] > 1e-4f) & static_cast<int32_t>(std::abs(c[0]) <= kMax) &
            static_cast<int32_t>(std::abs(c[1]) <= kMax) &
            static_cast<int32_t>(std::abs(c[2]) <= kMax);
    x[i] = (c[0] / c[3] * 0.5f + 0.5f) * fw;
    y[i] = (c[1] / c[3] * 0.5f + 0.5f) * fh;
    z[i] = c[2] / c[3];
    zv[i] = -(Dot3(v20, v21, v22, px, py, pz) + v23);
  }
}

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

// Inclusive rectangle of pixels a walk is clipped to (the view); fragment
// indices count from (x0, y0), rows of x1 - x0 + 1.
struct PixelRect {
  int x0, y0, x1, y1;
  int width() const { return x1 - x0 + 1; }
};

// The segment walk of kStrandMain for strands wider than a pixel (hw >
// 0.5; thinner ones: WalkThin): every pixel centre within reach of the
// segment a-b (pixels), half-open along the strand so joints are drawn
// once; the same pixels and coverage, found by spans instead of tests.
// Lines run along the major axis M (at fixed minor coordinate N). On a
// line, t and the signed distance to the axis, sd, are linear in M:
// inside a strand a centre belongs to the segment when t is in [0, 1) and
// |sd| < reach, two intervals, and along the span t, sd and the depth
// change by constant steps. Round caps (a strand's end segments) test
// each centre of the |sd| < reach interval against the exact distance
// instead.
// frag(index in clip, t, depth01, coverage); coverage may be 0, and then
// the fragment must add nothing.
template <class Frag>
void Walk(const ViewVertex& a, const ViewVertex& b, bool first, bool last, float hw,
          float cov_scale, const PixelRect& clip, Frag&& frag) {
  const float dx = b.x - a.x, dy = b.y - a.y;
  const bool major_x = std::abs(dx) >= std::abs(dy);
  const float aM = major_x ? a.x : a.y, aN = major_x ? a.y : a.x;
  const float dM = major_x ? dx : dy, dN = major_x ? dy : dx;
  if (std::abs(dM) < 1e-6f) return;  // a point: no length to cover
  const int cM0 = major_x ? clip.x0 : clip.y0, cM1 = major_x ? clip.x1 : clip.y1;
  const int cN0 = major_x ? clip.y0 : clip.x0, cN1 = major_x ? clip.y1 : clip.x1;
  const size_t row = static_cast<size_t>(clip.width());
  const size_t strideM = major_x ? 1 : row, strideN = major_x ? row : 1;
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
  const float view_lo = static_cast<float>(cM0) + 0.5f - aM;
  const float view_hi = static_cast<float>(cM1) + 0.5f - aM;
  const float cap_lo = std::min(0.0f, dM) - reach, cap_hi = std::max(0.0f, dM) + reach;
  const float cs = cov_scale, cs_reach = cov_scale * reach;
  int n0, n1;
  PixelRange(std::min(aN, aN + dN) - reach, std::max(aN, aN + dN) + reach, cN1 + 1, &n0, &n1);
  n0 = std::max(n0, cN0);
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
    // Centres m + 0.5 - aM in [lo, hi], within the clip: cM0 <= m0 <= m1 <= cM1.
    const float first_m = lo + aM - 0.5f, last_m = hi + aM - 0.5f;
    int m0 = static_cast<int>(first_m);
    m0 += static_cast<float>(m0) < first_m;   // ceil
    const int m1 = static_cast<int>(last_m);  // floor
    const float uM = static_cast<float>(m0) + 0.5f - aM;
    float t = (uM * dM + uN * dN) * inv_len2;
    size_t idx = static_cast<size_t>(n - cN0) * strideN + static_cast<size_t>(m0 - cM0) * strideM;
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

// The walk of a strand drawn at most a pixel wide (hw 0.5), as
// kStrandMain's thin branch: an anti-aliased line, two pixels per step
// along the major axis M, split by where the line crosses the step (the
// tent of the minor-axis distance dn, 1 - |dn|). The line covers 1 / cos
// of a pixel per step (sec = sqrt(1 + slope^2)), so each pixel gets
// cov_scale sec (1 - |dn|), at most 1: the same coverage per length at
// every angle. Steps whose centre has t in [0, 1) belong to the segment
// (joints drawn once); no caps (they would reach half a pixel).
//
// ThinLine is its set-up: steps m in [m0, m1] (pixels along M, within the
// clip), and at step m the minor coordinate aN + dN t - 0.5, clamped to
// [n_lo, n_hi], at t = clamp((m + 0.5 - aM) inv_dM, 0, 1); fragment
// indices (m - cM0) strideM + (n - cN0) strideN.
struct ThinLine {
  float aM, aN, dN, inv_dM, k, za, dz, n_lo, n_hi;
  int m0, m1, cM0, cN0, cN1, strideM, strideN;
};

// The set-up of segment a-b; false when it has no step.
inline bool SetUpThin(const ViewVertex& a, const ViewVertex& b, float cov_scale,
                      const PixelRect& clip, ThinLine* l) {
  const float dx = b.x - a.x, dy = b.y - a.y;
  const bool major_x = std::abs(dx) >= std::abs(dy);
  const float aM = major_x ? a.x : a.y, aN = major_x ? a.y : a.x;
  const float dM = major_x ? dx : dy, dN = major_x ? dy : dx;
  if (std::abs(dM) < 1e-6f) return false;
  const int cM0 = major_x ? clip.x0 : clip.y0, cM1 = major_x ? clip.x1 : clip.y1;
  const int cN0 = major_x ? clip.y0 : clip.x0, cN1 = major_x ? clip.y1 : clip.x1;
  const int row = clip.width();
  const float inv_dM = 1.0f / dM, slope = dN * inv_dM;
  // Steps m with t = (m + 0.5 - aM) / dM in [0, 1).
  auto floor_of = [](float x) { return static_cast<int>(x + 16384.0f) - 16384; };
  // (Clamped first: no int overflow; steps outside the clip are dropped.)
  const float c_lo = static_cast<float>(cM0) - 2.0f, c_hi = static_cast<float>(cM1) + 2.0f;
  const float lo = std::clamp(std::min(aM, aM + dM) - 0.5f, c_lo, c_hi);
  const float hi = std::clamp(std::max(aM, aM + dM) - 0.5f, c_lo, c_hi);
  int m0 = floor_of(lo), m1 = floor_of(hi);
  m0 += dM > 0.0f ? static_cast<float>(m0) < lo : 1;    // dM > 0: ceil(lo); else floor(lo) + 1
  if (dM > 0.0f && static_cast<float>(m1) == hi) --m1;  // dM > 0: t < 1 excludes hi itself
  *l = ThinLine{aM,
                aN,
                dN,
                inv_dM,
                cov_scale * std::sqrt(1.0f + slope * slope),
                a.ndc_z,
                b.ndc_z - a.ndc_z,
                static_cast<float>(cN0) - 2.0f,
                static_cast<float>(cN1) + 2.0f,
                std::max(m0, cM0),
                std::min(m1, cM1),
                cM0,
                cN0,
                cN1,
                major_x ? 1 : row,
                major_x ? row : 1};
  return l->m0 <= l->m1;
}

// frag(index in clip, t, depth01, coverage > 0) for every fragment of l.
template <class Frag>
void WalkThin(const ThinLine& l, Frag&& frag) {
  for (int m = l.m0; m <= l.m1; ++m) {
    // (The steps' range is exact; t only interpolates.)
    const float t = std::clamp((static_cast<float>(m) + 0.5f - l.aM) * l.inv_dM, 0.0f, 1.0f);
    // Exact floor (the minor coordinate clamped first: no int overflow).
    const float v = std::clamp(l.aN + l.dN * t - 0.5f, l.n_lo, l.n_hi);
    int n = static_cast<int>(v);
    n -= static_cast<float>(n) > v;
    const float f = v - static_cast<float>(n);
    const float d01 = (l.za + l.dz * t) * 0.5f + 0.5f;
    const size_t at = static_cast<size_t>(m - l.cM0) * l.strideM;
    if (n >= l.cN0 && n <= l.cN1 && f < 1.0f)
      frag(at + static_cast<size_t>(n - l.cN0) * l.strideN, t, d01,
           std::min(1.0f, l.k * (1.0f - f)));
    if (n + 1 >= l.cN0 && n + 1 <= l.cN1 && f > 0.0f)
      frag(at + static_cast<size_t>(n + 1 - l.cN0) * l.strideN, t, d01, std::min(1.0f, l.k * f));
  }
}

// Width of segment i of `segs` relative to the strand's: 1, narrowing
// linearly (at the segment's middle) over the last view.taper of the strand
// to view.tip_width (the twin of TipTaper in shaders.h).
inline float TipTaper(const StrandView& view, int i, int segs) {
  if (view.taper <= 0.0f) return 1.0f;
  const float u = (static_cast<float>(i) + 0.5f) / static_cast<float>(segs);
  const float k = std::clamp((u - (1.0f - view.taper)) / view.taper, 0.0f, 1.0f);
  return 1.0f - (1.0f - view.tip_width) * k;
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
  std::vector<float> taper(std::max(vps - 1, 0));  // the same for every strand
  for (int i = 0; i + 1 < vps; ++i) taper[i] = TipTaper(view, i, vps - 1);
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
      const float width_px = 2.0f * radius * taper[i] * view.width_scale *
                             (view.ortho ? view.px_per_m : view.px_per_m / zmid);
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

}  // namespace hairsim
