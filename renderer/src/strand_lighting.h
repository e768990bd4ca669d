// Light on the strands of the C++ shading pass: the opacity map's
// transmittance (the twin of kShadowLookup's Shadow() in shaders.h) and
// each strand's Kajiya-Kay radiance at its vertices (hair_shading.h).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "hair_shading.h"
#include "strand_raster.h"

namespace hairsim {

// Depth the body's shadow map may be off by before a point on a strand
// counts as behind the body (window depth units, as kShadowLookup's).
inline constexpr float kBodyShadowBias = 0.004f;

// kShadowLookup's BodyLit(): 0 where the body's depth map puts the point
// behind the body by more than bias, else 1. (nx, ny, nz): the point in the
// body's light view's window coordinates, [0, 1]^3 inside it.
inline float BodyLitAt(const StrandShadow& sh, float nx, float ny, float nz, float bias) {
  if (!(nx >= 0.0f && ny >= 0.0f && nx <= 1.0f && ny <= 1.0f)) return 1.0f;
  const int size = sh.body_size;
  const float fs = static_cast<float>(size);
  const int bx = std::min(static_cast<int>(nx * fs), size - 1);
  const int by = std::min(static_cast<int>(ny * fs), size - 1);
  return nz - bias > sh.body_depth[by * size + bx] ? 0.0f : 1.0f;
}

// kShadowLookup's HairTransmittance(): transmittance of the hair in front
// of the point along the light; (nx, ny, nz) in the opacity map's view.
inline float HairTransmittanceAt(const StrandShadow& sh, float nx, float ny, float nz) {
  if (!(nx >= 0.0f && ny >= 0.0f && nx <= 1.0f && ny <= 1.0f)) return 1.0f;
  const int size = sh.size, slices = sh.slices;
  const float fs = static_cast<float>(size);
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
  // Floors below are truncations of numbers >= -1 (std::floor is a library
  // call without SSE4.1).
  const float stx = nx * fs - 0.5f, sty = ny * fs - 0.5f;
  const int tx = static_cast<int>(stx + 1.0f) - 1, ty = static_cast<int>(sty + 1.0f) - 1;
  const float fx = stx - static_cast<float>(tx), fy = sty - static_cast<float>(ty);
  const float o00 = opacity_at(tx, ty), o10 = opacity_at(tx + 1, ty);
  const float o01 = opacity_at(tx, ty + 1), o11 = opacity_at(tx + 1, ty + 1);
  const float top = o00 + (o10 - o00) * fx, bottom = o01 + (o11 - o01) * fx;
  return std::exp(-(top + (bottom - top) * fy) / 1024.0f);  // kappa = 1
}

// The shadow kHairShade puts on a strand at a point: the body's (its
// depth map at (bx, by, bz)) times the hair's transmittance (the opacity
// map at (nx, ny, nz)).
inline float SegmentShadow(const StrandShadow& sh, float nx, float ny, float nz, float bx, float by,
                           float bz) {
  return BodyLitAt(sh, bx, by, bz, kBodyShadowBias) * HairTransmittanceAt(sh, nx, ny, nz);
}

// SegmentShadow at the first n points of the arrays, out[k] for point k.
void SegmentShadows(const StrandShadow& sh, int n, const float* nx, const float* ny,
                    const float* nz, const float* bx, const float* by, const float* bz, float* out);

// The body's light under the hair, per pixel of the camera's view (rows
// bottom up): kComposite's BodyUnder.
struct BodyLight {
  const float* ambient = nullptr;  // RGBA: linear RGB premultiplied by the coverage, coverage
  const float* direct = nullptr;   // RGBA: direct light under the body's own shadow
  const float* depth = nullptr;    // the body's depth, [0, 1]
  Eigen::Matrix4f inv_view_proj;   // the camera's
  Eigen::Vector3f light_dir;       // towards the light, unit
  int width = 0, height = 0;
  StrandShadow shadow;
  // Per run of kPixelRun pixels: nonzero where a pixel has body light
  // (BodyRuns); null: every run may have.
  const uint8_t* runs = nullptr;
};

// BodyLight::runs for npix pixels of ambient and direct light: a run is
// marked where any of its pixels has a nonzero ambient (or coverage) or
// direct word, so BodyUnder is 0 at every pixel of an unmarked run.
std::vector<uint8_t> BodyRuns(const float* ambient, const float* direct, size_t npix);

// Ambient plus direct light times the hair's transmittance at the body's
// point, 2 mm towards the light (hair lying on the skin still darkens it),
// linear RGB premultiplied.
inline void BodyUnder(const BodyLight& b, int x, int y, float out[3]) {
  const size_t p = static_cast<size_t>(y) * b.width + x;
  const float* ambient = b.ambient + 4 * p;
  for (int c = 0; c < 3; ++c) out[c] = ambient[c];
  const float* direct = b.direct + 4 * p;
  // Unlit (facing away, or in the body's own shadow): no direct light to
  // shadow.
  if (!(direct[0] > 0.0f || direct[1] > 0.0f || direct[2] > 0.0f)) return;
  float t = 1.0f;
  if (b.shadow.enabled) {
    const Eigen::Vector4f w = b.inv_view_proj * Eigen::Vector4f((x + 0.5f) / b.width * 2.0f - 1.0f,
                                                                (y + 0.5f) / b.height * 2.0f - 1.0f,
                                                                b.depth[p] * 2.0f - 1.0f, 1.0f);
    const Eigen::Vector3f q = w.head<3>() / w.w() + b.light_dir * 0.002f;
    const Eigen::Vector4f c = b.shadow.light_view_proj * q.homogeneous();
    const float inv_w = 0.5f / c.w();
    t = HairTransmittanceAt(b.shadow, c.x() * inv_w + 0.5f, c.y() * inv_w + 0.5f,
                            c.z() * inv_w + 0.5f);
  }
  for (int c = 0; c < 3; ++c) out[c] += direct[c] * t;
}

// The light on one strand: VertexRadiance at every vertex, and the segment
// middles in the light's views for the shadow lookup (one per segment, as
// kHairShade). The tangent is the central difference of the vertex's
// neighbours (the ends: one-sided).
class StrandLighting {
 public:
  void Compute(const StrandShadeInputs& in, const Eigen::Vector3f& light_dir,
               const StrandGeometry& g, int strand);
  // Transmittance at the middle of segment k (SegmentShadow's, found for
  // every segment by Compute).
  float Shadow(int k) const { return shadow_[k]; }
  // Radiance at vertex k under the shadow of one of its segments.
  Eigen::Vector3f Shadowed(int k, float shadow) const { return radiance_.Shadowed(k, shadow); }

 private:
  VertexRadiance radiance_;
  std::vector<float> p_[3], d_[3];   // positions, unnormalised tangents
  std::vector<float> nx_, ny_, nz_;  // segment middles in the opacity map's view
  std::vector<float> bx_, by_, bz_;  // and in the body's depth map's view
  std::vector<float> shadow_;        // per segment: SegmentShadow, 1 without shadows
};

}  // namespace hairsim
