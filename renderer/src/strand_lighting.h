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

// kShadowLookup's Shadow(): transmittance of the hair in front of p along
// the light, times the body's own shadow.
// (nx, ny, nz): the point in the light's window coordinates, [0, 1]^3
// inside its view (LightCoords).
inline float ShadowAt(const StrandShadow& sh, float nx, float ny, float nz, float bias) {
  if (!(nx >= 0.0f && ny >= 0.0f && nx <= 1.0f && ny <= 1.0f)) return 1.0f;
  const int size = sh.size, slices = sh.slices;
  const float fs = static_cast<float>(size);
  // Floors below are truncations of numbers >= -1 (std::floor is a library
  // call without SSE4.1).
  const int bsize = sh.body_size;
  const float fb = static_cast<float>(bsize);
  const int bx = std::min(static_cast<int>(nx * fb), bsize - 1);
  const int by = std::min(static_cast<int>(ny * fb), bsize - 1);
  const float lit = nz - bias > sh.body_depth[by * bsize + bx] ? 0.0f : 1.0f;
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

// The light on one strand: VertexRadiance at every vertex, and the segment
// middles in the light's view for the shadow lookup (one per segment, as
// kHairShade). The tangent is the central difference of the vertex's
// neighbours (the ends: one-sided).
class StrandLighting {
 public:
  void Compute(const StrandShadeInputs& in, const Eigen::Vector3f& light_dir,
               const StrandGeometry& g, int strand);
  // Transmittance at the middle of segment k.
  float Shadow(const StrandShadow& sh, int k) const {
    return sh.enabled ? ShadowAt(sh, nx_[k], ny_[k], nz_[k], 0.004f) : 1.0f;
  }
  // Radiance at vertex k under the shadow of one of its segments.
  Eigen::Vector3f Shadowed(int k, float shadow) const { return radiance_.Shadowed(k, shadow); }

 private:
  VertexRadiance radiance_;
  std::vector<float> p_[3], d_[3];   // positions, unnormalised tangents
  std::vector<float> nx_, ny_, nz_;  // segment middles from the light
};

}  // namespace hairsim
