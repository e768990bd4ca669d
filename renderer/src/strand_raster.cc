#include "strand_raster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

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

ViewVertex Project(const StrandView& v, const Vec3f& p) {
  const Eigen::Vector4f c = v.view_proj * p.homogeneous();
  ViewVertex out{};
  out.ok = c.w() > 1e-4f && std::isfinite(c.x()) && std::isfinite(c.y()) && std::isfinite(c.z());
  if (!out.ok) return out;
  out.x = (c.x() / c.w() * 0.5f + 0.5f) * static_cast<float>(v.width);
  out.y = (c.y() / c.w() * 0.5f + 0.5f) * static_cast<float>(v.height);
  out.ndc_z = c.z() / c.w();
  out.zview = -(v.view.row(2).head<3>().dot(p) + v.view(2, 3));
  return out;
}

// Most splats of one segment into the opacity map (a degenerate projection
// must not run away).
constexpr int kMaxSplats = 4096;

Vec3f Position(const StrandGeometry& g, size_t v) {
  return Vec3f(g.position[3 * v], g.position[3 * v + 1], g.position[3 * v + 2]);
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

// Calls seg(strand, i, a, b, hw, cov_scale) for every segment i of strands
// [s0, s1) that is in front of the eye and within reach of the view; per
// strand the vertices are projected once. hw: half width in pixels (at
// least half a pixel), cov_scale: the opacity of strands thinner than that.
template <class Segment>
void ForEachSegment(const StrandGeometry& g, const StrandView& view, int s0, int s1,
                    Segment&& seg) {
  const int vps = g.verts_per_strand;
  std::vector<ViewVertex> vv(static_cast<size_t>(vps));
  for (int s = s0; s < s1; ++s) {
    const size_t base = static_cast<size_t>(s) * vps;
    for (int i = 0; i < vps; ++i) vv[i] = Project(view, Position(g, base + i));
    const float radius = g.radius[s];
    for (int i = 0; i + 1 < vps; ++i) {
      const ViewVertex &a = vv[i], &b = vv[i + 1];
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
float ShadowAt(const StrandShadow& sh, const Vec3f& p, float bias) {
  if (!sh.enabled) return 1.0f;
  const Eigen::Vector4f c = sh.light_view_proj * p.homogeneous();
  const float inv_w = 0.5f / c.w();
  const float nx = c.x() * inv_w + 0.5f, ny = c.y() * inv_w + 0.5f, nz = c.z() * inv_w + 0.5f;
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

// kHairShade's Radiance() at one vertex, split as io = min(lit0 + lit1 *
// shadow, 4) so both segments sharing the vertex reuse it with their own
// shadow.
struct VertexRadiance {
  Vec3f lit0, lit1;
};

VertexRadiance Radiance(const StrandShadeInputs& in, const Vec3f& albedo, const Vec3f& L,
                        const Vec3f& p, const Vec3f& T, float f) {
  const HairShading& sh = in.shading;
  const Vec3f V = (in.eye.cast<float>() - p).normalized();
  const float s = static_cast<float>(sh.shininess_dry + (sh.shininess_wet - sh.shininess_dry) * f);
  const float fa = static_cast<float>(sh.fa_dry + (sh.fa_wet - sh.fa_dry) * f);
  const float ks = static_cast<float>(sh.ks_dry + (sh.ks_wet - sh.ks_dry) * f);
  const Vec3f ka = albedo * (1.0f - static_cast<float>(sh.wet_darkening) * f);
  const float tl = T.dot(L), tv = T.dot(V);
  const float sin_l = std::sqrt(std::max(0.0f, 1.0f - tl * tl));
  const float sin_v = std::sqrt(std::max(0.0f, 1.0f - tv * tv));
  const float base = sin_l * sin_v - tl * tv;
  // base^s < 1e-6 when (1 - base) s > 13.8 (ln base <= base - 1): most
  // vertices are off the highlight, and pow is the costliest call here.
  const float spec = (1.0f - base) * s < 13.8f ? std::pow(std::max(base, 0.0f), s) : 0.0f;
  const float amb = static_cast<float>(in.ambient);
  const Vec3f lc = in.light_color.cast<float>();
  VertexRadiance r;
  r.lit0 = (1.0f - fa) * ka * amb * 0.4f;
  r.lit1 =
      (1.0f - fa) * ka * amb * 0.6f +
      (fa * (static_cast<float>(sh.kd) * ka * sin_l + Vec3f::Constant(ks * spec))).cwiseProduct(lc);
  return r;
}

Vec3f ShadowedRadiance(const VertexRadiance& r, float shadow) {
  return (r.lit0 + r.lit1 * shadow).cwiseMin(4.0f);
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

// Chunks that get no strands (fewer strands than threads) stay empty and
// add nothing.
void StrandRaster::ResetScratch() {
  scratch_.resize(pool_->threads());
  for (auto& s : scratch_) s.clear();
}

void StrandRaster::Opacity(const StrandGeometry& g, const StrandView& light, const HairShading& sh,
                           int slices, std::vector<uint32_t>* out) {
  const size_t texels = static_cast<size_t>(light.width) * light.height;
  const size_t words = texels * slices;
  ResetScratch();
  const float alpha_dry = static_cast<float>(sh.alpha_dry);
  const float alpha_wet = static_cast<float>(sh.alpha_wet);
  const float fslices = static_cast<float>(slices);
  const float fw = static_cast<float>(light.width), fh = static_cast<float>(light.height);
  ParallelFor(pool_.get(), g.strand_count, [&](int s0, int s1, int chunk) {
    std::vector<uint32_t>& op = scratch_[chunk];
    op.assign(words, 0u);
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
            uint32_t* o = op.data();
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
  // cache lines) into the shaders' texel-major one.
  out->resize(words);
  const int chunks = static_cast<int>(scratch_.size());
  ParallelFor(pool_.get(), static_cast<int>(texels), [&](int t0, int t1, int) {
    for (size_t t = t0; t < static_cast<size_t>(t1); ++t) {
      uint32_t sum = 0;
      for (int k = 0; k < slices; ++k) {
        for (int c = 0; c < chunks; ++c)
          if (!scratch_[c].empty()) sum += scratch_[c][k * texels + t];
        (*out)[t * slices + k] = sum;
      }
    }
  });
}

void StrandRaster::Shade(const StrandGeometry& g, const StrandView& camera,
                         const StrandShadeInputs& in, std::vector<uint32_t>* accum) {
  // Per pixel and chunk: exact sums of r, g, b, weight and optical depth.
  constexpr int kSums = 5;
  const size_t npix = static_cast<size_t>(camera.width) * camera.height;
  ResetScratch();
  const HairShading& sh = in.shading;
  const float alpha_dry = static_cast<float>(sh.alpha_dry);
  const float alpha_wet = static_cast<float>(sh.alpha_wet);
  const float zref = static_cast<float>(in.zref), inv_layer = static_cast<float>(1.0 / in.layer);
  const Vec3f L = in.light_dir.normalized().cast<float>();
  const FragmentTables& tables = Tables();
  const int vps = g.verts_per_strand;
  const BodyOccluder occluder(in.body_depth, camera.width, camera.height, &body_tiles_);
  ParallelFor(pool_.get(), g.strand_count, [&](int s0, int s1, int chunk) {
    std::vector<uint32_t>& acc = scratch_[chunk];
    acc.assign(npix * kSums, 0u);
    std::vector<VertexRadiance> rad(static_cast<size_t>(vps));
    std::vector<uint8_t> rad_done(static_cast<size_t>(vps));
    int radiance_strand = -1;
    Vec3f albedo = Vec3f::Zero();  // of radiance_strand
    ForEachSegment(
        g, camera, s0, s1,
        [&](int s, int i, const ViewVertex& a, const ViewVertex& b, float hw, float cov_scale) {
          if (occluder.Hides(a, b, hw + 0.5f)) return;
          const size_t base = static_cast<size_t>(s) * vps;
          if (radiance_strand != s) {
            radiance_strand = s;
            albedo = Vec3f(g.color[3 * s], g.color[3 * s + 1], g.color[3 * s + 2]);
            std::fill(rad_done.begin(), rad_done.end(), 0);
          }
          // Radiance at the segment's two vertices, once per vertex and only
          // where a segment is drawn, with the tangent as the central
          // difference of the vertex's neighbours (the ends: one-sided).
          for (int k = i; k <= i + 1; ++k) {
            if (rad_done[k]) continue;
            rad_done[k] = 1;
            const Vec3f prev = Position(g, base + std::max(k - 1, 0));
            const Vec3f next = Position(g, base + std::min(k + 1, vps - 1));
            const Vec3f T = (next - prev + Vec3f::Constant(1e-9f)).normalized();
            rad[k] = Radiance(in, albedo, L, Position(g, base + k), T, g.wetness[base + k]);
          }
          // One shadow lookup per segment, at its middle (as kHairShade).
          const Vec3f mid = 0.5f * (Position(g, base + i) + Position(g, base + i + 1));
          const float shadow = ShadowAt(in.shadow, mid, 0.004f);
          const Vec3f io0 = ShadowedRadiance(rad[i], shadow),
                      io1 = ShadowedRadiance(rad[i + 1], shadow);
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
                 uint32_t* p = &acc[idx * kSums];
                 for (int k = 0; k < 4; ++k)
                   p[k] += static_cast<uint32_t>(static_cast<int32_t>(sum[k]));
                 p[4] += static_cast<uint32_t>(static_cast<int32_t>(tables.OpticalDepth(alpha)));
               });
        });
  });
  // Sum the chunks into the compute pass's layout: r, g, b wrap like the
  // atomics; weight and optical depth go into one word of two 16-bit sums
  // and its carry word, exactly as AddPair leaves them.
  accum->resize(npix * 5);
  const int chunks = static_cast<int>(scratch_.size());
  ParallelFor(pool_.get(), static_cast<int>(npix), [&](int p0, int p1, int) {
    for (size_t p = p0; p < static_cast<size_t>(p1); ++p) {
      uint32_t sum[kSums] = {};
      for (int c = 0; c < chunks; ++c)
        if (!scratch_[c].empty())
          for (int k = 0; k < kSums; ++k) sum[k] += scratch_[c][p * kSums + k];
      uint32_t* o = &(*accum)[p * 5];
      o[0] = sum[0], o[1] = sum[1], o[2] = sum[2];
      const uint64_t pair = uint64_t{sum[3]} + (uint64_t{sum[4]} << 16);
      const uint32_t low_carries = sum[3] >> 16, wraps = static_cast<uint32_t>(pair >> 32);
      o[3] = static_cast<uint32_t>(pair);
      o[4] = (low_carries & 0xFFFFu) | (wraps << 16);
    }
  });
}

}  // namespace hairsim
