#include "strand_raster.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>

#include "hairsim/sim/thread_pool.h"
#include "srgb.h"
#include "strand_lighting.h"
#include "strand_walk.h"
#include "strand_walk8.h"

namespace hairsim {
namespace {

using Vec3f = Eigen::Vector3f;

// Per pixel and thread chunk, Shade's exact sums of r, g, b, weight and
// optical depth.
constexpr int kSums = 5;

// Most splats of one segment into the opacity map (a degenerate projection
// must not run away).
constexpr int kMaxSplats = 4096;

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
#if HAIRSIM_THIN_LANES
  // static_cast<int32_t>(OpticalDepth(alpha)) in the lanes set in `lanes`
  // (all ones; the others 0), the same operations lane by lane.
  __m256i OpticalDepth8(__m256 alpha, __m256 lanes) const {
    const __m256 top = _mm256_set1_ps(kAlphaTop);
    const int above =
        _mm256_movemask_ps(_mm256_and_ps(_mm256_cmp_ps(alpha, top, _CMP_GE_OQ), lanes));
    // Table lanes: below the top (and not NaN: !(alpha >= top) holds for it too).
    const __m256 in_table = _mm256_andnot_ps(_mm256_cmp_ps(alpha, top, _CMP_NLT_UQ), lanes);
    const __m256 u = _mm256_mul_ps(alpha, _mm256_set1_ps(kAlphaSteps / kAlphaTop));
    const __m256i k = _mm256_and_si256(_mm256_cvttps_epi32(u), _mm256_castps_si256(in_table));
    const __m256 zero = _mm256_setzero_ps();
    const __m256 lo = _mm256_mask_i32gather_ps(zero, od.data(), k, in_table, 4);
    const __m256 hi = _mm256_mask_i32gather_ps(zero, od.data() + 1, k, in_table, 4);
    const __m256 v = _mm256_add_ps(
        lo, _mm256_mul_ps(_mm256_sub_ps(hi, lo), _mm256_sub_ps(u, _mm256_cvtepi32_ps(k))));
    __m256i out = _mm256_and_si256(_mm256_cvttps_epi32(v), _mm256_castps_si256(in_table));
    if (above != 0) {  // nearly opaque fragments: the log, lane by lane
      alignas(32) float a[8];
      alignas(32) int32_t o[8];
      _mm256_store_ps(a, alpha);
      _mm256_store_si256(reinterpret_cast<__m256i*>(o), out);
      for (unsigned bits = static_cast<unsigned>(above); bits != 0; bits &= bits - 1) {
        const int i = __builtin_ctz(bits);
        o[i] = static_cast<int32_t>(OpticalDepth(a[i]));
      }
      out = _mm256_load_si256(reinterpret_cast<const __m256i*>(o));
    }
    return out;
  }
#endif
};

const FragmentTables& Tables() {
  static const FragmentTables t;  // constant tables, built once
  return t;
}

// What the body's depth says of a segment before any of its fragments is
// walked, from the nearest and farthest body depth of every 8x8-pixel tile
// of its band: hidden (behind the body on every tile: each fragment would
// fail its depth test; skipped), clear (in front of it on every tile: each
// would pass; walked without the test and its gather), or neither (each
// fragment tested). Figure 5: 22%, 58% and 20% of the segments.
enum class BodyCover { kHidden, kClear, kTest };

class BodyOccluder {
 public:
  // Rows of tiles in chunks on `pool`; `tiles` holds (nearest, farthest)
  // per tile.
  BodyOccluder(const float* depth, int width, int height, ThreadPool* pool,
               std::vector<float>* tiles)
      : tiles_x_((width + kTile - 1) / kTile), tiles_y_((height + kTile - 1) / kTile) {
    const size_t n = static_cast<size_t>(tiles_x_) * tiles_y_;
    tiles->resize(2 * n);
    float* range = tiles->data();
    ParallelFor(pool, tiles_y_, [&](int ty0, int ty1, int) {
      for (int ty = ty0; ty < ty1; ++ty)
        for (int tx = 0; tx < tiles_x_; ++tx) {
          float lo = 1.0f, hi = 0.0f;
          for (int y = ty * kTile; y < std::min(height, (ty + 1) * kTile); ++y) {
            const float* row = depth + static_cast<size_t>(y) * width;
            for (int x = tx * kTile; x < std::min(width, (tx + 1) * kTile); ++x)
              lo = std::min(lo, row[x]), hi = std::max(hi, row[x]);
          }
          range[2 * (ty * tiles_x_ + tx)] = lo, range[2 * (ty * tiles_x_ + tx) + 1] = hi;
        }
    });
    range_ = range;
  }
  // Conservative: the tiles tested may be more than those the segment's
  // pixels lie in (a tile more at a range's ends), never fewer. Depth is
  // linear along the segment, so its fragments lie between the ends'
  // depths; kClearMargin covers the rounding of a fragment's interpolated
  // depth past the farther end's.
  BodyCover Cover(const ViewVertex& a, const ViewVertex& b, float reach) const {
    constexpr float kClearMargin = 1e-6f;  // window depth; ~16 ulps at 1
    const float nearest = std::min(a.ndc_z, b.ndc_z) * 0.5f + 0.5f;
    const float farthest = std::max(a.ndc_z, b.ndc_z) * 0.5f + 0.5f + kClearMargin;
    int tx0, tx1, ty0, ty1;
    TileRange(std::min(a.x, b.x) - reach, std::max(a.x, b.x) + reach, tiles_x_, &tx0, &tx1);
    TileRange(std::min(a.y, b.y) - reach, std::max(a.y, b.y) + reach, tiles_y_, &ty0, &ty1);
    if (tx1 - tx0 <= 1 && ty1 - ty0 <= 1) {
      // At most 2x2 tiles (most segments): all four read, no branch.
      const float* r00 = &range_[2 * (ty0 * tiles_x_ + tx0)];
      const float* r01 = &range_[2 * (ty0 * tiles_x_ + tx1)];
      const float* r10 = &range_[2 * (ty1 * tiles_x_ + tx0)];
      const float* r11 = &range_[2 * (ty1 * tiles_x_ + tx1)];
      const float lo = std::min(std::min(r00[0], r01[0]), std::min(r10[0], r11[0]));
      const float hi = std::max(std::max(r00[1], r01[1]), std::max(r10[1], r11[1]));
      return farthest < lo  ? BodyCover::kClear
             : nearest > hi ? BodyCover::kHidden
                            : BodyCover::kTest;
    }
    auto every_tile = [&](auto&& holds) {
      for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx)
          if (!holds(&range_[2 * (ty * tiles_x_ + tx)])) return false;
      return true;
    };
    if (every_tile([&](const float* r) { return farthest < r[0]; })) return BodyCover::kClear;
    return every_tile([&](const float* r) { return nearest > r[1]; }) ? BodyCover::kHidden
                                                                      : BodyCover::kTest;
  }

 private:
  static constexpr int kTile = 8;
  // Tiles [t0, t1] of `tiles` holding the pixel centres in [lo, hi]
  // (pixel x's centre is x + 0.5), clamped to the view. The first pixel is
  // ceil(lo - 0.5); its truncation may lie one pixel lower, across a tile
  // edge, so t0 may be one tile too low (never too high).
  static void TileRange(float lo, float hi, int tiles, int* t0, int* t1) {
    const float top = static_cast<float>(tiles * kTile);  // clamped first: no int overflow
    lo = std::clamp(lo - 0.5f, 0.0f, top - 1.0f);
    hi = std::clamp(hi - 0.5f, 0.0f, top - 1.0f);
    *t0 = static_cast<int>(lo) / kTile;
    *t1 = static_cast<int>(hi) / kTile;
  }
  int tiles_x_, tiles_y_;
  const float* range_ = nullptr;
};

}  // namespace

StrandRaster::StrandRaster(int threads, bool lanes)
    : pool_(std::make_unique<ThreadPool>(threads)), lanes_(lanes) {}
StrandRaster::~StrandRaster() = default;

template <typename Fn>
void StrandRaster::ForEachStrandBlock(std::vector<SumBuffer>* sums, int strands, size_t words,
                                      size_t runs, Fn&& fn) {
  sums->resize(pool_->threads());
  for (SumBuffer& b : *sums) b.filled = false;  // a thread that takes no block adds nothing
  // Blocks of 64 strands: ~150 for figure 5.
  ParallelForBlocks(pool_.get(), strands, 64, [&](int s0, int s1, int thread) {
    SumBuffer& b = (*sums)[thread];
    if (!b.filled) {
      if (b.words.size() != words || b.runs.size() != runs) {
        b.words.assign(words, 0u);
        b.runs.assign(runs, 0);
      } else if (!b.clean) {
        std::fill(b.words.begin(), b.words.end(), 0u);
        std::fill(b.runs.begin(), b.runs.end(), 0);
      }
      b.filled = true;
      b.clean = false;
    }
    fn(s0, s1, thread, &b);
  });
}

std::vector<StrandRaster::SumBuffer*> StrandRaster::Filled(std::vector<SumBuffer>* sums) {
  std::vector<SumBuffer*> filled;
  for (SumBuffer& b : *sums)
    if (b.filled) filled.push_back(&b);
  return filled;
}

std::vector<uint32_t> StrandRaster::Sums() const {
  std::vector<uint32_t> sums;
  for (const SumBuffer& b : shade_sums_) {
    if (!b.filled) continue;  // a thread that took no block
    sums.resize(b.words.size());
    for (size_t w = 0; w < b.words.size(); ++w) sums[w] += b.words[w];
  }
  return sums;
}

namespace {

// The opacity map's sizes and the strand opacity's range, for SplatSegment.
struct OpacityTarget {
  int width, height, slices;
  size_t texels;  // width * height
  float alpha_dry, alpha_wet;
};

// Adds a splat's four values v (texels (ix, iy), (ix + 1, iy), (ix, iy +
// 1), (ix + 1, iy + 1) of slice k; ix or iy may be -1) to those in the map
// and marks in `runs` the run of kPixelRun texels (index within a slice)
// of each.
void AddSplat(const OpacityTarget& map, int k, int ix, int iy, const uint32_t v[4], uint32_t* o,
              uint8_t* runs) {
  const ptrdiff_t texel = static_cast<ptrdiff_t>(iy) * map.width + ix;  // in the slice
  const ptrdiff_t at = static_cast<ptrdiff_t>(k) * static_cast<ptrdiff_t>(map.texels) + texel;
  const ptrdiff_t offset[4] = {0, 1, map.width, map.width + 1};
  if (ix >= 0 && iy >= 0 && ix + 1 < map.width && iy + 1 < map.height) {
    for (int c = 0; c < 4; ++c) {
      o[at + offset[c]] += v[c];
      runs[(texel + offset[c]) >> kPixelRunShift] = 1;
    }
    return;
  }
  for (int c = 0; c < 4; ++c) {
    const int x = ix + (c & 1), y = iy + (c >> 1);
    if (x >= 0 && y >= 0 && x < map.width && y < map.height) {
      o[at + offset[c]] += v[c];
      runs[(texel + offset[c]) >> kPixelRunShift] = 1;
    }
  }
}

// A segment's splat set-up (pixels of the map): n samples, 1 / n, and each
// sample's opacity mass, alpha * width * length / n (what the walk's
// coverage adds up to) but for alpha, * 1024.
struct SplatSetUp {
  int n;
  float inv_n, mass;
};
inline SplatSetUp SetUpSplat(float dx, float dy, float hw, float cov_scale) {
  const float len = std::min(std::sqrt(dx * dx + dy * dy), static_cast<float>(kMaxSplats));
  int n = static_cast<int>(len);
  n = std::max(1, n + (static_cast<float>(n) < len));  // ceil (not a library call)
  const float inv_n = 1.0f / static_cast<float>(n);
  return {n, inv_n, 2.0f * hw * cov_scale * std::max(len, 1e-3f) * inv_n * 1024.0f};
}

// kOpacity's SplatSegment: samples at most a pixel apart along segment i
// of strand s, each splatting its share of the segment's opacity bilinearly
// into the slice at its depth of o (slice-major, alpha * 1024), AddSplat.
void SplatSegment(const StrandGeometry& g, const OpacityTarget& map, int s, int i,
                  const ViewVertex& a, const ViewVertex& b, float hw, float cov_scale, uint32_t* o,
                  uint8_t* runs) {
  const float alpha_dry = map.alpha_dry, alpha_wet = map.alpha_wet;
  const int slices = map.slices;
  const float fslices = static_cast<float>(slices);
  const float fw = static_cast<float>(map.width), fh = static_cast<float>(map.height);
  const size_t v0 = static_cast<size_t>(s) * g.verts_per_strand + i;
  const float w0 = g.wetness[v0], w1 = g.wetness[v0 + 1];
  const float dx = b.x - a.x, dy = b.y - a.y;
  const SplatSetUp u = SetUpSplat(dx, dy, hw, cov_scale);
  for (int j = 0; j < u.n; ++j) {
    const float t = (static_cast<float>(j) + 0.5f) * u.inv_n;
    const float f = w0 + (w1 - w0) * t;
    const float m = (alpha_dry + (alpha_wet - alpha_dry) * f) * u.mass;
    const float depth01 = (a.ndc_z + (b.ndc_z - a.ndc_z) * t) * 0.5f + 0.5f;
    const int k = std::clamp(static_cast<int>(depth01 * fslices), 0, slices - 1);
    const float px = a.x + dx * t - 0.5f, py = a.y + dy * t - 0.5f;
    if (!(px > -1.0f && py > -1.0f && px < fw && py < fh)) continue;
    const int ix = static_cast<int>(px + 1.0f) - 1, iy = static_cast<int>(py + 1.0f) - 1;
    const float fx = px - static_cast<float>(ix), fy = py - static_cast<float>(iy);
    const float weight[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
    uint32_t v[4];
    for (int c = 0; c < 4; ++c) v[c] = static_cast<uint32_t>(m * weight[c] + 0.5f);
    AddSplat(map, k, ix, iy, v, o, runs);
  }
}

#if HAIRSIM_THIN_LANES
// Eight segments' splats (SplatSegment) as AVX2 lanes, sample j of each at
// once: the same operations in the same order lane by lane, so each texel
// gets the same sums. A segment goes to the lanes only while every value
// it adds stays below 2^31 (one instruction per conversion; SplatSegment
// otherwise): its mass below MassBound.
struct SplatLanes {
  static constexpr int kLanes = 8;
  alignas(32) float ax[kLanes], ay[kLanes], az[kLanes], dx[kLanes], dy[kLanes], dz[kLanes];
  alignas(32) float w0[kLanes], dw[kLanes], inv_n[kLanes], mass[kLanes];
  alignas(32) int32_t n[kLanes];
  int count = 0;
  // The mass below which a segment's values stay below 2^30 (its opacity
  // at most 1 or the map's larger alpha); 0, no segment, where the map's
  // words reach 2^31 (int32 indices).
  static float MassBound(const OpacityTarget& map) {
    if (map.texels * map.slices >= (size_t{1} << 31)) return 0.0f;
    return 1073741824.0f / std::max({map.alpha_dry, map.alpha_wet, 1.0f});
  }
  void Add(const ViewVertex& a, const ViewVertex& b, float w0_, float w1_, const SplatSetUp& u) {
    const int i = count++;
    ax[i] = a.x, ay[i] = a.y, az[i] = a.ndc_z;
    dx[i] = b.x - a.x, dy[i] = b.y - a.y, dz[i] = b.ndc_z - a.ndc_z;
    w0[i] = w0_, dw[i] = w1_ - w0_, inv_n[i] = u.inv_n, mass[i] = u.mass, n[i] = u.n;
  }
};

void SplatLanes8(SplatLanes* l, const OpacityTarget& map, uint32_t* o, uint8_t* runs) {
  for (int i = l->count; i < SplatLanes::kLanes; ++i) {  // the unused lanes take no sample
    l->ax[i] = l->ay[i] = l->az[i] = l->dx[i] = l->dy[i] = l->dz[i] = 0.0f;
    l->w0[i] = l->dw[i] = l->inv_n[i] = l->mass[i] = 0.0f;
    l->n[i] = 0;
  }
  auto F = [](const float* p) { return _mm256_load_ps(p); };
  auto S = [](float v) { return _mm256_set1_ps(v); };
  const __m256 ax = F(l->ax), ay = F(l->ay), az = F(l->az), dx = F(l->dx), dy = F(l->dy);
  const __m256 dz = F(l->dz), w0 = F(l->w0), dw = F(l->dw), inv_n = F(l->inv_n);
  const __m256 mass = F(l->mass);
  const __m256i n = _mm256_load_si256(reinterpret_cast<const __m256i*>(l->n));
  const __m256 alpha_dry = S(map.alpha_dry), dalpha = S(map.alpha_wet - map.alpha_dry);
  const __m256 half = S(0.5f), one = S(1.0f), minus_one = S(-1.0f);
  const __m256 fw = S(static_cast<float>(map.width)), fh = S(static_cast<float>(map.height));
  const __m256i ione = _mm256_set1_epi32(1);
  int most = 0;
  for (int i = 0; i < SplatLanes::kLanes; ++i) most = std::max(most, l->n[i]);
  for (int j = 0; j < most; ++j) {
    const __m256 t = _mm256_mul_ps(_mm256_add_ps(S(static_cast<float>(j)), half), inv_n);
    const __m256 f = _mm256_add_ps(w0, _mm256_mul_ps(dw, t));
    const __m256 m = _mm256_mul_ps(_mm256_add_ps(alpha_dry, _mm256_mul_ps(dalpha, f)), mass);
    const __m256 depth01 =
        _mm256_add_ps(_mm256_mul_ps(_mm256_add_ps(az, _mm256_mul_ps(dz, t)), half), half);
    const __m256i k = _mm256_min_epi32(
        _mm256_max_epi32(
            _mm256_cvttps_epi32(_mm256_mul_ps(depth01, S(static_cast<float>(map.slices)))),
            _mm256_setzero_si256()),
        _mm256_set1_epi32(map.slices - 1));
    const __m256 px = _mm256_sub_ps(_mm256_add_ps(ax, _mm256_mul_ps(dx, t)), half);
    const __m256 py = _mm256_sub_ps(_mm256_add_ps(ay, _mm256_mul_ps(dy, t)), half);
    const __m256 inside = _mm256_and_ps(
        _mm256_and_ps(_mm256_cmp_ps(px, minus_one, _CMP_GT_OQ),
                      _mm256_cmp_ps(py, minus_one, _CMP_GT_OQ)),
        _mm256_and_ps(_mm256_cmp_ps(px, fw, _CMP_LT_OQ), _mm256_cmp_ps(py, fh, _CMP_LT_OQ)));
    // (Padded lanes have n = 0: they take no sample.)
    const int take = _mm256_movemask_ps(
        _mm256_and_ps(inside, _mm256_castsi256_ps(_mm256_cmpgt_epi32(n, _mm256_set1_epi32(j)))));
    if (take == 0) continue;
    const __m256i ix = _mm256_sub_epi32(_mm256_cvttps_epi32(_mm256_add_ps(px, one)), ione);
    const __m256i iy = _mm256_sub_epi32(_mm256_cvttps_epi32(_mm256_add_ps(py, one)), ione);
    const __m256 fx = _mm256_sub_ps(px, _mm256_cvtepi32_ps(ix));
    const __m256 fy = _mm256_sub_ps(py, _mm256_cvtepi32_ps(iy));
    const __m256 gx = _mm256_sub_ps(one, fx), gy = _mm256_sub_ps(one, fy);
    const __m256 weight[4] = {_mm256_mul_ps(gx, gy), _mm256_mul_ps(fx, gy), _mm256_mul_ps(gx, fy),
                              _mm256_mul_ps(fx, fy)};
    alignas(32) uint32_t v[4][8];
    for (int c = 0; c < 4; ++c)
      _mm256_store_si256(reinterpret_cast<__m256i*>(v[c]),
                         _mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(m, weight[c]), half)));
    alignas(32) int32_t kk[8], xx[8], yy[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(kk), k);
    _mm256_store_si256(reinterpret_cast<__m256i*>(xx), ix);
    _mm256_store_si256(reinterpret_cast<__m256i*>(yy), iy);
    for (unsigned bits = static_cast<unsigned>(take); bits != 0; bits &= bits - 1) {
      const int i = __builtin_ctz(bits);
      const uint32_t vi[4] = {v[0][i], v[1][i], v[2][i], v[3][i]};
      AddSplat(map, kk[i], xx[i], yy[i], vi, o, runs);
    }
  }
  l->count = 0;
}
#endif

#if HAIRSIM_THIN_LANES
// Eight thin segments' lines and their shading along t (Shade's fragment,
// lane by lane): opacity alpha0 + dalpha t, depth weight weight0 + dweight
// t, shadowed radiance io0 + dio t.
struct ThinShadeLanes {
  ThinLanes lines;
  alignas(32) float alpha0[8], dalpha[8], weight0[8], dweight[8], io0[3][8], dio[3][8];
  void Pad() {
    lines.Pad();
    for (int i = lines.count; i < ThinLanes::kLanes; ++i) {
      alpha0[i] = dalpha[i] = weight0[i] = dweight[i] = 0.0f;
      for (int c = 0; c < 3; ++c) io0[c][i] = dio[c][i] = 0.0f;
    }
  }
};

// Shade's fragment for the lanes' every step, the same operations in the
// same order: each pixel gets the same sums.
// body_depth null: every fragment is in front of the body (BodyCover::kClear).
void ShadeThinLanes(ThinShadeLanes* b, const FragmentTables& tables, const float* body_depth,
                    uint32_t* acc, uint8_t* runs) {
  b->Pad();
  auto F = [](const float* p) { return _mm256_load_ps(p); };
  const __m256 alpha0 = F(b->alpha0), dalpha = F(b->dalpha);
  const __m256 weight0 = F(b->weight0), dweight = F(b->dweight);
  const __m256 io0[3] = {F(b->io0[0]), F(b->io0[1]), F(b->io0[2])};
  const __m256 dio[3] = {F(b->dio[0]), F(b->dio[1]), F(b->dio[2])};
  const __m256 scale = _mm256_set1_ps(1048576.0f), sixteen = _mm256_set1_ps(16.0f);
  const __m256 half = _mm256_set1_ps(0.5f);
  WalkThin8(b->lines, [&](const ThinStep& s) {
    // The body's depth test (a fragment behind the body adds nothing).
    __m256 kept = s.ok;
    if (body_depth != nullptr) {
      const __m256 body =
          _mm256_mask_i32gather_ps(_mm256_setzero_ps(), body_depth, s.index, s.ok, 4);
      kept = _mm256_andnot_ps(_mm256_cmp_ps(s.depth01, body, _CMP_GT_OQ), s.ok);
    }
    const int keep = _mm256_movemask_ps(kept);
    if (keep == 0) return;
    const __m256 alpha =
        _mm256_mul_ps(_mm256_add_ps(alpha0, _mm256_mul_ps(dalpha, s.t)), s.coverage);
    const __m256 w = _mm256_mul_ps(
        _mm256_mul_ps(alpha, _mm256_add_ps(weight0, _mm256_mul_ps(dweight, s.t))), scale);
    __m256i sum[4];
    for (int c = 0; c < 3; ++c)
      sum[c] =
          _mm256_cvttps_epi32(_mm256_mul_ps(w, _mm256_add_ps(io0[c], _mm256_mul_ps(dio[c], s.t))));
    sum[3] = _mm256_cvttps_epi32(_mm256_add_ps(_mm256_div_ps(w, sixteen), half));
    // Lane i's four sums side by side: rows (i & 3), half (i >> 2).
    const __m256i rg_lo = _mm256_unpacklo_epi32(sum[0], sum[1]);
    const __m256i rg_hi = _mm256_unpackhi_epi32(sum[0], sum[1]);
    const __m256i bw_lo = _mm256_unpacklo_epi32(sum[2], sum[3]);
    const __m256i bw_hi = _mm256_unpackhi_epi32(sum[2], sum[3]);
    alignas(32) uint32_t four[4][8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(four[0]), _mm256_unpacklo_epi64(rg_lo, bw_lo));
    _mm256_store_si256(reinterpret_cast<__m256i*>(four[1]), _mm256_unpackhi_epi64(rg_lo, bw_lo));
    _mm256_store_si256(reinterpret_cast<__m256i*>(four[2]), _mm256_unpacklo_epi64(rg_hi, bw_hi));
    _mm256_store_si256(reinterpret_cast<__m256i*>(four[3]), _mm256_unpackhi_epi64(rg_hi, bw_hi));
    alignas(32) int32_t index[8], od[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(index), s.index);
    _mm256_store_si256(reinterpret_cast<__m256i*>(od), tables.OpticalDepth8(alpha, kept));
    for (unsigned bits = static_cast<unsigned>(keep); bits != 0; bits &= bits - 1) {
      const int i = __builtin_ctz(bits);
      uint32_t* p = acc + static_cast<size_t>(index[i]) * kSums;
      const __m128i* q = reinterpret_cast<const __m128i*>(&four[i & 3][4 * (i >> 2)]);
      _mm_storeu_si128(
          reinterpret_cast<__m128i*>(p),
          _mm_add_epi32(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)), _mm_load_si128(q)));
      p[4] += static_cast<uint32_t>(od[i]);
      runs[index[i] >> kPixelRunShift] = 1;
      // The pixel two steps on: a line down the view reaches a new cache
      // line every step, and eight lanes' strides are too many streams for
      // the hardware's prefetcher.
      _mm_prefetch(reinterpret_cast<const char*>(p + 2 * kSums * b->lines.strideM[i]), _MM_HINT_T0);
    }
  });
  b->lines.count = 0;
}
#endif

}  // namespace

void StrandRaster::Opacity(const StrandGeometry& g, const StrandView& light, const HairShading& sh,
                           int slices, std::vector<uint32_t>* out) {
  const size_t texels = static_cast<size_t>(light.width) * light.height;
  const size_t words = texels * slices;
  const OpacityTarget target{light.width,
                             light.height,
                             slices,
                             texels,
                             static_cast<float>(sh.alpha_dry),
                             static_cast<float>(sh.alpha_wet)};
#if HAIRSIM_THIN_LANES
  std::vector<SplatLanes> lanes(pool_->threads());
  const float lane_mass = lanes_ ? SplatLanes::MassBound(target) : 0.0f;
#endif
  ForEachStrandBlock(
      &opacity_sums_, g.strand_count, words, PixelRuns(texels),
      [&](int s0, int s1, [[maybe_unused]] int thread, SumBuffer* sums) {
        uint32_t* o = sums->words.data();
        uint8_t* runs = sums->runs.data();
        ForEachSegment(
            g, light, s0, s1,
            [&](int s, int i, const ViewVertex& a, const ViewVertex& b, float hw, float cov_scale) {
#if HAIRSIM_THIN_LANES
              const SplatSetUp u = SetUpSplat(b.x - a.x, b.y - a.y, hw, cov_scale);
              if (u.mass < lane_mass) {
                const size_t v0 = static_cast<size_t>(s) * g.verts_per_strand + i;
                SplatLanes& l = lanes[thread];
                l.Add(a, b, g.wetness[v0], g.wetness[v0 + 1], u);
                if (l.count == SplatLanes::kLanes) SplatLanes8(&l, target, o, runs);
                return;
              }
#endif
              SplatSegment(g, target, s, i, a, b, hw, cov_scale, o, runs);
            });
#if HAIRSIM_THIN_LANES
        if (lanes[thread].count > 0) SplatLanes8(&lanes[thread], target, o, runs);
#endif
      });
  // Sum the chunks and run the prefix along each texel's slices, from the
  // chunks' slice-major layout (the four texels of a splat share one or two
  // cache lines) into the shaders' texel-major one. A block of 16 texels at
  // a time: each slice of a block is one cache line of every chunk, read in
  // order (texel by texel, the reads strode 256 KB from slice to slice).
  // Each word is cleared as it is read (SumBuffer); a block no splat
  // marked is zero in every chunk and is not read.
  out->resize(words);
  constexpr int kBlock = kPixelRun;
  const std::vector<SumBuffer*> filled = Filled(&opacity_sums_);
  std::vector<uint32_t*> chunks;
  for (SumBuffer* b : filled) chunks.push_back(b->words.data());
  const int blocks = static_cast<int>((texels + kBlock - 1) / kBlock);
  ParallelFor(pool_.get(), blocks, [&](int b0, int b1, int) {
    for (int blk = b0; blk < b1; ++blk) {
      const size_t t0 = static_cast<size_t>(blk) * kBlock;
      const int nt = static_cast<int>(std::min<size_t>(kBlock, texels - t0));
      bool marked = false;
      for (const SumBuffer* b : filled) marked |= b->runs[blk] != 0;
      if (!marked) {
        std::fill_n(out->begin() + t0 * slices, static_cast<size_t>(nt) * slices, 0u);
        continue;
      }
      uint32_t sum[kBlock] = {};
      for (int k = 0; k < slices; ++k) {
        const size_t row = static_cast<size_t>(k) * texels + t0;
        for (uint32_t* c : chunks)
          for (int j = 0; j < nt; ++j) {
            sum[j] += c[row + j];
            c[row + j] = 0;
          }
        for (int j = 0; j < nt; ++j) (*out)[(t0 + j) * slices + k] = sum[j];
      }
    }
  });
  for (SumBuffer* b : filled) {
    std::fill(b->runs.begin(), b->runs.end(), 0);
    b->clean = true;
  }
}

void StrandRaster::Shade(const StrandGeometry& g, const StrandView& camera,
                         const StrandShadeInputs& in) {
  const size_t npix = static_cast<size_t>(camera.width) * camera.height;
  const HairShading& sh = in.shading;
  const float opacity_dry = static_cast<float>(sh.opacity_dry);
  const float opacity_wet = static_cast<float>(sh.opacity_wet);
  const float zref = static_cast<float>(in.zref), inv_layer = static_cast<float>(1.0 / in.layer);
  const Vec3f L = in.light_dir.normalized().cast<float>();
  const FragmentTables& tables = Tables();
  const int vps = g.verts_per_strand;
  const BodyOccluder occluder(in.body_depth, camera.width, camera.height, pool_.get(),
                              &body_tiles_);
  const PixelRect view_rect{0, 0, camera.width - 1, camera.height - 1};
  std::vector<StrandLighting> lighting(pool_->threads());
#if HAIRSIM_THIN_LANES
  // Per thread: the segments whose fragments take the body's depth test,
  // and those clear of the body.
  std::vector<ThinShadeLanes> thin(2 * pool_->threads());
#endif
  ForEachStrandBlock(
      &shade_sums_, g.strand_count, npix * kSums, PixelRuns(npix),
      [&](int s0, int s1, int thread, SumBuffer* sums) {
        uint32_t* acc = sums->words.data();
        uint8_t* runs = sums->runs.data();
        StrandLighting& rad = lighting[thread];
        int radiance_strand = -1;
        ForEachSegment(
            g, camera, s0, s1,
            [&](int s, int i, const ViewVertex& a, const ViewVertex& b, float hw, float cov_scale) {
              const BodyCover cover = occluder.Cover(a, b, hw + 0.5f);
              if (cover == BodyCover::kHidden) return;
              // (A wide walk's depth steps along a span may round past the
              // ends' depths: always tested.)
              const bool test = cover == BodyCover::kTest || hw > 0.5f;
              const size_t base = static_cast<size_t>(s) * vps;
              // Radiance at all the strand's vertices once one of its segments
              // is drawn.
              if (radiance_strand != s) {
                radiance_strand = s;
                rad.Compute(in, L, g, s);
              }
              // One shadow lookup per segment, at its middle (as kHairShade).
              const float shadow = rad.Shadow(i);
              const Vec3f io0 = rad.Shadowed(i, shadow), io1 = rad.Shadowed(i + 1, shadow);
              // Along the segment the opacity and the depth weight are
              // interpolated between their values at the ends (kHairShade does
              // the same).
              const float alpha0 = opacity_dry + (opacity_wet - opacity_dry) * g.wetness[base + i];
              const float alpha1 =
                  opacity_dry + (opacity_wet - opacity_dry) * g.wetness[base + i + 1];
              const float weight0 = tables.Weight(std::max(0.0f, a.zview - zref) * inv_layer);
              const float weight1 = tables.Weight(std::max(0.0f, b.zview - zref) * inv_layer);
              auto frag = [&](size_t idx, float t, float depth01, float cov) {
                if (test && depth01 > in.body_depth[idx]) return;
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
                runs[idx >> kPixelRunShift] = 1;
              };
              if (hw <= 0.5f) {
                ThinLine line;
                if (!SetUpThin(a, b, cov_scale, view_rect, &line)) return;
#if HAIRSIM_THIN_LANES
                if (!lanes_) return WalkThin(line, frag);
                ThinShadeLanes& lanes = thin[2 * thread + (test ? 0 : 1)];
                const int lane = lanes.lines.Add(line);
                lanes.alpha0[lane] = alpha0, lanes.dalpha[lane] = alpha1 - alpha0;
                lanes.weight0[lane] = weight0, lanes.dweight[lane] = weight1 - weight0;
                for (int c = 0; c < 3; ++c)
                  lanes.io0[c][lane] = io0[c], lanes.dio[c][lane] = io1[c] - io0[c];
                if (lanes.lines.count == ThinLanes::kLanes)
                  ShadeThinLanes(&lanes, tables, test ? in.body_depth : nullptr, acc, runs);
#else
                WalkThin(line, frag);
#endif
              } else {
                Walk(a, b, i == 0, i + 2 == vps, hw, cov_scale, view_rect, frag);
              }
            });
#if HAIRSIM_THIN_LANES
        for (int k = 0; k < 2; ++k)
          if (thin[2 * thread + k].lines.count > 0)
            ShadeThinLanes(&thin[2 * thread + k], tables, k == 0 ? in.body_depth : nullptr, acc,
                           runs);
#endif
      });
}

namespace {

// kComposite's pixel: the hair's sums (kSums words) over `under` (the body's
// light, premultiplied by `coverage`) and the background, into o (sRGB RGBA8).
void CompositePixel(const uint32_t sum[kSums], const float body_under[3], float coverage,
                    const Vec3f& bg, bool transparent, const SrgbEncoder& encode, uint8_t o[4]) {
  float under[3];
  for (int k = 0; k < 3; ++k) under[k] = body_under[k] + bg[k] * (1.0f - coverage);
  float trans = 1.0f, hair[3] = {0.0f, 0.0f, 0.0f};
  if ((sum[3] | sum[4]) != 0) {  // hair here
    const float w = 16.0f * static_cast<float>(sum[3]), od = static_cast<float>(sum[4]);
    trans = std::exp(-od / 4096.0f);
    for (int k = 0; k < 3; ++k) hair[k] = w > 0.0f ? static_cast<float>(sum[k]) / w : 0.0f;
  }
  // Opaque: alpha 1. Transparent: the coverage, colour unpremultiplied.
  const float alpha = transparent ? 1.0f - (1.0f - coverage) * trans : 1.0f;
  o[3] = transparent ? static_cast<uint8_t>(std::clamp(alpha, 0.0f, 1.0f) * 255.0f + 0.5f)
                     : uint8_t{255};
  const float unpremultiply = alpha > 0.0f ? 1.0f / alpha : 0.0f;
  for (int k = 0; k < 3; ++k)
    o[k] = encode((hair[k] * (1.0f - trans) + under[k] * trans) * unpremultiply);
}

}  // namespace

void StrandRaster::Composite(const BodyLight& body_light, const Vec3& background, bool transparent,
                             uint8_t* out) {
  const int width = body_light.width, height = body_light.height;
  static const SrgbEncoder encode;  // a constant table, built once
  const Vec3f bg = transparent ? Vec3f(Vec3f::Zero()) : Vec3f(background.cast<float>());
  // Runs with neither hair nor body light are the background's pixel.
  const std::vector<SumBuffer*> filled = Filled(&shade_sums_);
  const size_t npix = static_cast<size_t>(width) * height, nruns = PixelRuns(npix);
  hair_runs_.assign(nruns, 0);
  for (const SumBuffer* b : filled)
    for (size_t r = 0; r < nruns; ++r) hair_runs_[r] |= b->runs[r];
  const uint32_t no_sums[kSums] = {};
  const float no_light[3] = {0.0f, 0.0f, 0.0f};
  uint8_t bare[4];
  CompositePixel(no_sums, no_light, 0.0f, bg, transparent, encode, bare);
  // Rows in blocks of 16 (hair pixels cost more than bare ones), each row
  // in the pieces its runs cut it into.
  ParallelForBlocks(pool_.get(), height, 16, [&](int y0, int y1, int) {
    for (int y = y0; y < y1; ++y) {
      const size_t row = static_cast<size_t>(y) * width;
      uint8_t* o = out + 4 * (static_cast<size_t>(height - 1 - y) * width);
      for (int x0 = 0; x0 < width;) {
        const size_t p0 = row + x0, run = p0 >> kPixelRunShift;
        const int x1 =
            static_cast<int>(std::min<size_t>(width, ((run + 1) << kPixelRunShift) - row));
        const bool hair = hair_runs_[run] != 0;
        if (!hair && body_light.runs != nullptr && body_light.runs[run] == 0) {
          for (int x = x0; x < x1; ++x) std::memcpy(o + 4 * x, bare, 4);
          x0 = x1;
          continue;
        }
        // Read and cleared (SumBuffer): only runs a fragment was added to.
        uint32_t sum[kPixelRun * kSums] = {};
        if (hair)
          for (SumBuffer* b : filled) {
            uint32_t* c = b->words.data() + p0 * kSums;
            for (int k = 0; k < (x1 - x0) * kSums; ++k) sum[k] += c[k], c[k] = 0;
          }
        for (int x = x0; x < x1; ++x) {
          float under[3];
          BodyUnder(body_light, x, y, under);
          CompositePixel(&sum[(x - x0) * kSums], under, body_light.ambient[4 * (row + x) + 3], bg,
                         transparent, encode, o + 4 * x);
        }
        x0 = x1;
      }
    }
  });
  for (SumBuffer* b : filled) {
    std::fill(b->runs.begin(), b->runs.end(), 0);
    b->clean = true;
  }
}

}  // namespace hairsim
