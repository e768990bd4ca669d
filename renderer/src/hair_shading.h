// Kajiya-Kay hair shading (docs/MODEL.md 6), the one home of the formula
// for both strand paths:
//
//   io = (1 - fa) ka Id (kAmbientUnshadowed + kAmbientShadowed S)
//      + fa (kd ka sin(T, L) + ks p^s) Ii S
//      + fa kd scatter ka^2 Ii (1 - S),                capped at kRadianceMax,
//   p  = max(0, sin(T, L) sin(T, V) - (T.L)(T.V)),    ka = albedo (1 - wet_darkening f),
//
// with alpha, s, fa and ks interpolated from dry to wet by the vertex's
// wetness f and S the light's transmittance (hair and body shadow). The
// last term is the light the hair in front scattered on (ka once more for
// the hair it crossed), so shadowed hair keeps its hue.
// HairShading and Light (scene.h) are the parameters of both: the compute
// shaders read them from one uniform block (ShadingBlock, mirrored by
// kShadingGlsl), the C++ path from the structs themselves. Both
// implementations are below; hair_shading_test holds them to the same
// numbers per input.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hairsim/renderer/scene.h"

namespace hairsim {

// Share of the ambient light that the hair's shadow leaves, and the share
// it scales: in full shadow a strand keeps 40% of its ambient light.
inline constexpr float kAmbientUnshadowed = 0.4f;
inline constexpr float kAmbientShadowed = 0.6f;
static_assert(kAmbientUnshadowed + kAmbientShadowed == 1.0f);
// Cap of one vertex's radiance, linear RGB (a highlight saturates rather
// than dominating a pixel's weighted sum).
inline constexpr float kRadianceMax = 4.0f;

// The GLSL block HairShadingBlock (std140: scalars packed, each vec4 at a
// multiple of 16 bytes), bound at uniform binding kShadingBinding.
struct ShadingBlock {
  float alpha_dry, alpha_wet, s_dry, s_wet, fa_dry, fa_wet, ks_dry, ks_wet;
  float kd, wet_darkening, ambient, ambient_unshadowed, ambient_shadowed, radiance_max;
  float opacity_dry, opacity_wet;
  float scatter, pad[3];
  float light_dir[4];    // xyz: towards the light, unit
  float light_color[4];  // xyz: incoming light Ii, linear RGB
  float eye[4];          // xyz: the camera, m
};
static_assert(sizeof(ShadingBlock) == 128);
inline constexpr int kShadingBinding = 0;

ShadingBlock MakeShadingBlock(const HairShading& shading, const Light& light, const Vec3& eye);

// The block and Radiance(albedo, p, T, f, shadow) -> linear RGB,
// StrandAlpha(f) (the light's) and StrandOpacity(f) (the camera's), for the
// compute shaders (after kVersion).
extern const char* const kShadingGlsl;

// The C++ Radiance at the n vertices of one strand, split as
//   io = min(lit0 + lit1 * shadow, kRadianceMax)
// so the two segments sharing a vertex reuse it with their own shadow.
// Vector loops over the strand (pow, skipped off the highlight, in a
// scalar loop of its own).
class VertexRadiance {
 public:
  struct Inputs {
    const float *px, *py, *pz;                            // positions, m
    const float* wet;                                     // wetness
    const float *dx, *dy, *dz;                            // tangents, not necessarily unit
    Eigen::Vector3f albedo, eye, light_dir, light_color;  // light_dir unit, towards the light
    float ambient = 0;
  };
  void Compute(const HairShading& shading, const Inputs& in, int n);
  Eigen::Vector3f Shadowed(int k, float shadow) const {
    return Eigen::Vector3f(std::min(lit0_[0][k] + lit1_[0][k] * shadow, kRadianceMax),
                           std::min(lit0_[1][k] + lit1_[1][k] * shadow, kRadianceMax),
                           std::min(lit0_[2][k] + lit1_[2][k] * shadow, kRadianceMax));
  }

 private:
  std::vector<float> lit0_[3], lit1_[3];
  std::vector<float> base_, s_, fa_, ks_, dark_, sin_l_, spec_;
};

}  // namespace hairsim
