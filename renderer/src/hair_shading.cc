// Kajiya-Kay hair shading, GLSL and C++ side by side (see hair_shading.h).
#include "hair_shading.h"

#include <algorithm>
#include <cmath>

#include "float_math.h"

namespace hairsim {

ShadingBlock MakeShadingBlock(const HairShading& sh, const Light& light, const Vec3& eye) {
  auto f = [](double v) { return static_cast<float>(v); };
  const Vec3 l = light.direction.normalized();
  return ShadingBlock{f(sh.alpha_dry),
                      f(sh.alpha_wet),
                      f(sh.shininess_dry),
                      f(sh.shininess_wet),
                      f(sh.fa_dry),
                      f(sh.fa_wet),
                      f(sh.ks_dry),
                      f(sh.ks_wet),
                      f(sh.kd),
                      f(sh.wet_darkening),
                      f(light.ambient),
                      kAmbientUnshadowed,
                      kAmbientShadowed,
                      kRadianceMax,
                      f(sh.opacity_dry),
                      f(sh.opacity_wet),
                      f(sh.scatter),
                      {0.0f, 0.0f, 0.0f},
                      {f(l.x()), f(l.y()), f(l.z()), 0.0f},
                      {f(light.color.x()), f(light.color.y()), f(light.color.z()), 0.0f},
                      {f(eye.x()), f(eye.y()), f(eye.z()), 1.0f}};
}

// GLSL: the formula once per call, at a segment's end (kHairShade).
const char* const kShadingGlsl = R"(
layout(std140, binding = 0) uniform HairShadingBlock {
  float sh_alpha_dry, sh_alpha_wet, sh_s_dry, sh_s_wet, sh_fa_dry, sh_fa_wet, sh_ks_dry, sh_ks_wet;
  float sh_kd, sh_wet_darkening, sh_ambient, sh_ambient_unshadowed, sh_ambient_shadowed;
  float sh_radiance_max, sh_opacity_dry, sh_opacity_wet;
  float sh_scatter, sh_pad0, sh_pad1, sh_pad2;
  vec4 sh_light_dir, sh_light_color, sh_eye;
};
float StrandAlpha(float f) { return mix(sh_alpha_dry, sh_alpha_wet, f); }
float StrandOpacity(float f) { return mix(sh_opacity_dry, sh_opacity_wet, f); }
// Kajiya-Kay at point p with wetness f, unit tangent T and light
// transmittance `shadow` (linear RGB).
vec3 Radiance(vec3 albedo, vec3 p, vec3 T, float f, float shadow) {
  vec3 L = sh_light_dir.xyz;
  vec3 V = normalize(sh_eye.xyz - p);
  float s = mix(sh_s_dry, sh_s_wet, f);
  float fa = mix(sh_fa_dry, sh_fa_wet, f);
  float ks = mix(sh_ks_dry, sh_ks_wet, f);
  vec3 ka = albedo * (1.0 - sh_wet_darkening * f);
  float tl = dot(T, L), tv = dot(T, V);
  float sin_l = sqrt(max(0.0, 1.0 - tl * tl)), sin_v = sqrt(max(0.0, 1.0 - tv * tv));
  float spec = pow(max(0.0, sin_l * sin_v - tl * tv), s);  // <V, R> on the reflection cone
  vec3 io = (1.0 - fa) * ka * sh_ambient * (sh_ambient_unshadowed + sh_ambient_shadowed * shadow)
          + fa * (sh_kd * ka * sin_l + vec3(ks * spec)) * sh_light_color.xyz * shadow
          + fa * sh_kd * sh_scatter * ka * ka * sh_light_color.xyz * (1.0 - shadow);
  return min(io, vec3(sh_radiance_max));
}
)";

namespace {

// The terms of the formula that do not depend on the colour channel, per
// vertex (plain arrays: GCC vectorises the loop only over restrict
// pointers): the highlight's base p and exponent s, fa, ks, the wet
// darkening and sin(T, L).
struct TermsIn {
  const VertexRadiance::Inputs& in;
  double s_dry, s_wet, fa_dry, fa_wet, ks_dry, ks_wet;
  float wd;  // wet darkening
};
void Terms(const TermsIn& t, int n, float* __restrict base, float* __restrict s,
           float* __restrict fa, float* __restrict ks, float* __restrict dark,
           float* __restrict sin_l) {
  const VertexRadiance::Inputs& in = t.in;
  const float* __restrict px = in.px, * __restrict py = in.py, * __restrict pz = in.pz;
  const float* __restrict wet = in.wet;
  const float* __restrict dx = in.dx, * __restrict dy = in.dy, * __restrict dz = in.dz;
  const float ex = in.eye.x(), ey = in.eye.y(), ez = in.eye.z();
  const float lx = in.light_dir.x(), ly = in.light_dir.y(), lz = in.light_dir.z();
  for (int k = 0; k < n; ++k) {
    // T = (d + 1e-9).normalized(), V = (eye - p).normalized().
    float tx = dx[k] + 1e-9f, ty = dy[k] + 1e-9f, tz = dz[k] + 1e-9f;
    const float tn2 = Dot3(tx, ty, tz, tx, ty, tz);
    const float tn = std::sqrt(tn2 > 0.0f ? tn2 : 1.0f);
    tx /= tn, ty /= tn, tz /= tn;
    float vx = ex - px[k], vy = ey - py[k], vz = ez - pz[k];
    const float vn2 = Dot3(vx, vy, vz, vx, vy, vz);
    const float vn = std::sqrt(vn2 > 0.0f ? vn2 : 1.0f);
    vx /= vn, vy /= vn, vz /= vn;
    const double f = wet[k];
    s[k] = static_cast<float>(t.s_dry + (t.s_wet - t.s_dry) * f);
    fa[k] = static_cast<float>(t.fa_dry + (t.fa_wet - t.fa_dry) * f);
    ks[k] = static_cast<float>(t.ks_dry + (t.ks_wet - t.ks_dry) * f);
    dark[k] = 1.0f - t.wd * wet[k];
    const float tl = Dot3(tx, ty, tz, lx, ly, lz), tv = Dot3(tx, ty, tz, vx, vy, vz);
    sin_l[k] = std::sqrt(std::max(0.0f, 1.0f - tl * tl));
    const float sin_v = std::sqrt(std::max(0.0f, 1.0f - tv * tv));
    base[k] = sin_l[k] * sin_v - tl * tv;
  }
}

// One colour channel: the shadow-free part lit0 and the part the shadow
// scales, lit1.
void Lit(int n, float albedo, float amb, float kd, float scatter, float lc,
         const float* __restrict fa, const float* __restrict ks, const float* __restrict dark,
         const float* __restrict sin_l, const float* __restrict spec, float* __restrict lit0,
         float* __restrict lit1) {
  for (int k = 0; k < n; ++k) {
    const float ka = albedo * dark[k];
    const float scattered = fa[k] * kd * scatter * ka * ka * lc;  // at S = 0, gone at S = 1
    lit0[k] = (1.0f - fa[k]) * ka * amb * kAmbientUnshadowed + scattered;
    lit1[k] = (1.0f - fa[k]) * ka * amb * kAmbientShadowed +
              fa[k] * (kd * ka * sin_l[k] + ks[k] * spec[k]) * lc - scattered;
  }
}

}  // namespace

void VertexRadiance::Compute(const HairShading& sh, const Inputs& in, int n) {
  for (auto* v : {&base_, &s_, &fa_, &ks_, &dark_, &sin_l_, &spec_}) v->resize(n);
  for (int c = 0; c < 3; ++c) lit0_[c].resize(n), lit1_[c].resize(n);
  Terms({in, sh.shininess_dry, sh.shininess_wet, sh.fa_dry, sh.fa_wet, sh.ks_dry, sh.ks_wet,
         static_cast<float>(sh.wet_darkening)},
        n, base_.data(), s_.data(), fa_.data(), ks_.data(), dark_.data(), sin_l_.data());
  // base^s < 1e-6 when (1 - base) s > 13.8 (ln base <= base - 1): most
  // vertices are off the highlight, and pow is the costliest call here.
  for (int k = 0; k < n; ++k)
    spec_[k] = (1.0f - base_[k]) * s_[k] < 13.8f ? std::pow(std::max(base_[k], 0.0f), s_[k]) : 0.0f;
  for (int c = 0; c < 3; ++c)
    Lit(n, in.albedo[c], in.ambient, static_cast<float>(sh.kd), static_cast<float>(sh.scatter),
        in.light_color[c], fa_.data(), ks_.data(), dark_.data(), sin_l_.data(), spec_.data(),
        lit0_[c].data(), lit1_[c].data());
}

}  // namespace hairsim
