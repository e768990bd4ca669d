// GLSL sources of the GL backend (see gl_renderer.h for the passes).
#pragma once

namespace hairsim::shaders {

inline constexpr const char* kVersion = "#version 450 core\n";

// Strand buffers and the walk over one segment's pixels, shared by the
// strand passes: kStrandCommon, then the pass (which defines FRAGMENT(ivec2
// pix, float t, float depth01, float zview, float coverage), or
// SPLAT_SEGMENT to splat each segment instead of walking it), then
// kStrandMain.
inline constexpr const char* kStrandCommon = R"(
layout(local_size_x = 64) in;
layout(std430, binding = 0) readonly buffer Positions { float pos[]; };   // 3 per vertex, m
layout(std430, binding = 1) readonly buffer Wetness { float wet[]; };     // per vertex
layout(std430, binding = 2) readonly buffer Strands { vec4 strand[]; };   // rgb albedo, drawn radius (0: not drawn)
uniform int u_verts_per_strand;
uniform int u_segment_count;
uniform mat4 u_view_proj;
uniform mat4 u_view;
uniform vec2 u_viewport;       // pixels
uniform float u_px_per_m;      // pixels per metre at unit view depth (perspective) or constant (ortho)
uniform int u_ortho;
uniform float u_width_scale;
uniform float u_taper, u_tip_width;  // HairShading's

// Width of segment i of `segs` relative to the strand's (TipTaper in
// strand_walk.h).
float TipTaper(int i, int segs) {
  if (u_taper <= 0.0) return 1.0;
  float k = clamp(((float(i) + 0.5) / float(segs) - (1.0 - u_taper)) / u_taper, 0.0, 1.0);
  return 1.0 - (1.0 - u_tip_width) * k;
}

vec3 VertexPos(int v) { return vec3(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]); }

// Per-segment values the FRAGMENT body may use.
vec3 g_p0, g_p1;     // world end points
vec3 g_t0, g_t1;     // curve tangents at the ends (central differences along the strand)
float g_w0, g_w1;    // wetness at the ends
vec4 g_strand;       // albedo, radius
float g_cov_scale;   // sub-pixel width as opacity, <= 1
)";

// The walk itself; follows the pass's FRAGMENT definition.
inline constexpr const char* kStrandMain = R"(
void main() {
  int seg = int(gl_GlobalInvocationID.x);
  if (seg >= u_segment_count) return;
  int segs = u_verts_per_strand - 1;
  int s = seg / segs, i = seg - s * segs;
  int v0 = s * u_verts_per_strand + i;
  g_p0 = VertexPos(v0);
  g_p1 = VertexPos(v0 + 1);
  vec3 pm = i > 0 ? VertexPos(v0 - 1) : g_p0;
  vec3 pp = i < segs - 1 ? VertexPos(v0 + 2) : g_p1;
  g_t0 = normalize(g_p1 - pm + vec3(1e-9));
  g_t1 = normalize(pp - g_p0 + vec3(1e-9));
  g_w0 = wet[v0];
  g_w1 = wet[v0 + 1];
  g_strand = strand[s];
  if (g_strand.w <= 0.0) return;  // left out by the level of detail
  vec4 c0 = u_view_proj * vec4(g_p0, 1.0), c1 = u_view_proj * vec4(g_p1, 1.0);
  if (c0.w <= 1e-4 || c1.w <= 1e-4) return;  // behind the eye
  vec3 n0 = c0.xyz / c0.w, n1 = c1.xyz / c1.w;
  if (n0.z < -1.0 && n1.z < -1.0) return;
  vec2 a = (n0.xy * 0.5 + 0.5) * u_viewport, b = (n1.xy * 0.5 + 0.5) * u_viewport;
  float za = -(u_view * vec4(g_p0, 1.0)).z, zb = -(u_view * vec4(g_p1, 1.0)).z;
  float zmid = max(0.5 * (za + zb), 1e-3);
  float width_px = 2.0 * g_strand.w * TipTaper(i, segs) * u_width_scale *
                   (u_ortho == 1 ? u_px_per_m : u_px_per_m / zmid);
  float hw = max(0.5, 0.5 * width_px);   // never thinner than one pixel...
  g_cov_scale = min(1.0, width_px);      // ...thinner strands become transparent
#ifdef SPLAT_SEGMENT
  SPLAT_SEGMENT(a, b, n0.z, n1.z, 2.0 * hw * g_cov_scale);
#else
  SEGMENT_BEGIN();
  ivec2 vp = ivec2(u_viewport);
  vec2 d = b - a;
  bool major_x = abs(d.x) >= abs(d.y);
  float aM = major_x ? a.x : a.y, aN = major_x ? a.y : a.x;
  float dM = major_x ? d.x : d.y, dN = major_x ? d.y : d.x;
  int sizeM = major_x ? vp.x : vp.y, sizeN = major_x ? vp.y : vp.x;
  if (hw <= 0.5) {
    // A strand at most a pixel wide, as WalkThin (strand_walk.h): two
    // pixels per step along the major axis, split by where the line
    // crosses it, sec(angle) * cov_scale * (1 - |minor distance|) each.
    if (abs(dM) < 1e-6) return;
    float inv_dM = 1.0 / dM, slope = dN * inv_dM;
    float k = g_cov_scale * sqrt(1.0 + slope * slope);
    float lo = clamp(min(aM, aM + dM) - 0.5, -2.0, float(sizeM) + 1.0);
    float hi = clamp(max(aM, aM + dM) - 0.5, -2.0, float(sizeM) + 1.0);
    int m0 = dM > 0.0 ? int(ceil(lo)) : int(floor(lo)) + 1;
    int m1 = dM > 0.0 ? int(ceil(hi)) - 1 : int(floor(hi));
    m0 = max(m0, 0), m1 = min(m1, sizeM - 1);
    for (int m = m0; m <= m1; ++m) {
      float t = clamp((float(m) + 0.5 - aM) * inv_dM, 0.0, 1.0);
      float v = aN + dN * t - 0.5;
      int n = int(floor(v));
      float f = v - float(n);
      float depth01 = mix(n0.z, n1.z, t) * 0.5 + 0.5;
      float zview = mix(za, zb, t);
      if (n >= 0 && n < sizeN && f < 1.0)
        FRAGMENT(major_x ? ivec2(m, n) : ivec2(n, m), t, depth01, zview, min(1.0, k * (1.0 - f)));
      if (n + 1 >= 0 && n + 1 < sizeN && f > 0.0)
        FRAGMENT(major_x ? ivec2(m, n + 1) : ivec2(n + 1, m), t, depth01, zview, min(1.0, k * f));
    }
    return;
  }
  bool first = i == 0, last = i == segs - 1;
  // A wider strand: pixel centres within reach = hw + 0.5 of the segment
  // have coverage. Walk
  // the major axis over the band's extent (the segment's span, widened by
  // the band's slant and, at the strand's ends, by the round caps), and on
  // each line only the centres within the band.
  float len2 = max(dot(d, d), 1e-8);
  float reach = hw + 0.5;
  float slant = reach * abs(dN) * inversesqrt(len2);
  float lo_m = min(aM, aM + dM) - slant, hi_m = max(aM, aM + dM) + slant;
  // A round cap reaches `reach` either side of its end point; pixels past the
  // far side belong to the next segment and fail the ownership test below.
  if (first) lo_m = min(lo_m, aM - reach), hi_m = max(hi_m, aM + reach);
  if (last) lo_m = min(lo_m, aM + dM - reach), hi_m = max(hi_m, aM + dM + reach);
  int m0 = max(0, int(ceil(lo_m - 0.5))), m1 = min(sizeM - 1, int(floor(hi_m - 0.5)));
  if (m1 - m0 > 4096) return;  // degenerate projection
  float inv_dM = abs(dM) > 1e-6 ? 1.0 / dM : 0.0;
  float hh = reach * sqrt(1.0 + dN * dN * inv_dM * inv_dM);  // band half height along the minor axis
  for (int m = m0; m <= m1; ++m) {
    float minor = aN + dN * clamp((float(m) + 0.5 - aM) * inv_dM, 0.0, 1.0);
    int n0i = max(0, int(ceil(minor - hh - 0.5))), n1i = min(sizeN - 1, int(floor(minor + hh - 0.5)));
    for (int n = n0i; n <= n1i; ++n) {
      ivec2 pix = major_x ? ivec2(m, n) : ivec2(n, m);
      vec2 p = vec2(pix) + 0.5;
      float t = dot(p - a, d) / len2;
      // Half-open ownership so joints of a strand are not covered twice.
      if ((t < 0.0 && !first) || (t >= 1.0 && !last)) continue;
      float tc = clamp(t, 0.0, 1.0);
      float dist = length(p - (a + d * tc));
      float coverage = clamp(reach - dist, 0.0, 1.0);
      if (coverage <= 0.0) continue;
      float depth01 = mix(n0.z, n1.z, tc) * 0.5 + 0.5;
      float zview = mix(za, zb, tc);
      FRAGMENT(pix, tc, depth01, zview, coverage * g_cov_scale);
    }
  }
#endif
}
)";

// Pass 1a: opacity shadow map from the light. Seen from the light a
// segment is a pixel or two long, so instead of the walk each segment
// splats samples at most a texel apart, each with its share of the opacity
// the walk's coverage would add up to (alpha * width * length; StrandAlpha
// from hair_shading.h), bilinearly into the four texels around it: the
// same opacity for less work.
inline constexpr const char* kOpacity = R"(
layout(std430, binding = 3) buffer Opacity { uint opacity[]; };  // size^2 * slices, alpha * 1024
uniform int u_shadow_size;
uniform int u_slices;
void SplatSegment(vec2 a, vec2 b, float za, float zb, float width_px) {
  float len = length(b - a);
  int n = clamp(int(ceil(len)), 1, 4096);
  float mass = width_px * max(len, 1e-3) / float(n) * 1024.0;
  for (int j = 0; j < n; ++j) {
    float t = (float(j) + 0.5) / float(n);
    float m = StrandAlpha(mix(g_w0, g_w1, t)) * mass;
    float depth01 = mix(za, zb, t) * 0.5 + 0.5;
    int k = clamp(int(depth01 * float(u_slices)), 0, u_slices - 1);
    vec2 p = mix(a, b, t) - 0.5;
    if (!(p.x > -1.0 && p.y > -1.0 && p.x < float(u_shadow_size) && p.y < float(u_shadow_size))) continue;
    ivec2 i0 = ivec2(floor(p));
    vec2 f = p - vec2(i0);
    for (int c = 0; c < 4; ++c) {
      ivec2 tx = i0 + ivec2(c & 1, c >> 1);
      if (any(lessThan(tx, ivec2(0))) || any(greaterThanEqual(tx, ivec2(u_shadow_size)))) continue;
      float wgt = ((c & 1) == 1 ? f.x : 1.0 - f.x) * ((c >> 1) == 1 ? f.y : 1.0 - f.y);
      atomicAdd(opacity[(tx.y * u_shadow_size + tx.x) * u_slices + k], uint(m * wgt + 0.5));
    }
  }
}
#define SPLAT_SEGMENT(a, b, za, zb, width_px) SplatSegment(a, b, za, zb, width_px)
)";

// Pass 1b: running sum of opacity along each shadow texel's slices.
inline constexpr const char* kOpacityPrefix = R"(
layout(local_size_x = 64) in;
layout(std430, binding = 3) buffer Opacity { uint opacity[]; };
uniform int u_texels;
uniform int u_slices;
void main() {
  int t = int(gl_GlobalInvocationID.x);
  if (t >= u_texels) return;
  uint sum = 0u;
  for (int k = 0; k < u_slices; ++k) {
    sum += opacity[t * u_slices + k];
    opacity[t * u_slices + k] = sum;
  }
}
)";

// Shadow lookup shared by the body and hair shading: transmittance of the
// hair in front of world point p along the light, and the body's own shadow.
inline constexpr const char* kShadowLookup = R"(
layout(std430, binding = 3) readonly buffer OpacityR { uint opacity_r[]; };
uniform mat4 u_light_view_proj;       // the opacity map's view
uniform mat4 u_body_light_view_proj;  // the body's depth map's view (the body's bounds only)
uniform int u_shadow_size;
uniform int u_slices;
uniform int u_shadows;
uniform float u_kappa;                 // optical depth per unit of summed alpha
layout(binding = 1) uniform sampler2D u_body_light_depth;
// Summed opacity in front of light depth z at texel tx (interpolated between slices).
float OpacityAt(ivec2 tx, float z) {
  tx = clamp(tx, ivec2(0), ivec2(u_shadow_size - 1));
  float s = clamp(z * float(u_slices) - 0.5, 0.0, float(u_slices) - 1.0);
  int k = int(floor(s));
  int base = (tx.y * u_shadow_size + tx.x) * u_slices;
  float before = k > 0 ? float(opacity_r[base + k - 1]) : 0.0;
  return mix(before, float(opacity_r[base + k]), s - float(k)) / 1024.0;
}
// Point p in a light view's window coordinates, [0, 1]^3 inside it.
vec3 LightCoords(mat4 view_proj, vec3 p) {
  vec4 c = view_proj * vec4(p, 1.0);
  return c.xyz / c.w * 0.5 + 0.5;
}
bool OutsideLight(vec3 n) {
  return any(lessThan(n.xy, vec2(0.0))) || any(greaterThan(n.xy, vec2(1.0)));
}
// 0 where the body's depth map puts p behind the body (by more than bias), else 1.
float BodyLit(vec3 p, float bias) {
  vec3 n = LightCoords(u_body_light_view_proj, p);
  if (u_shadows == 0 || OutsideLight(n)) return 1.0;
  int size = textureSize(u_body_light_depth, 0).x;  // finer than the opacity map
  float body = texelFetch(u_body_light_depth, clamp(ivec2(n.xy * float(size)), ivec2(0), ivec2(size - 1)), 0).r;
  return n.z - bias > body ? 0.0 : 1.0;
}
// Transmittance of the hair in front of p along the light.
float HairTransmittance(vec3 p) {
  vec3 n = LightCoords(u_light_view_proj, p);
  if (u_shadows == 0 || OutsideLight(n)) return 1.0;
  vec2 st = n.xy * float(u_shadow_size) - 0.5;
  ivec2 t0 = ivec2(floor(st));
  vec2 fr = st - vec2(t0);
  // Bilinear between texels, so strands crossing texels are not blocky.
  float sum = mix(mix(OpacityAt(t0, n.z), OpacityAt(t0 + ivec2(1, 0), n.z), fr.x),
                  mix(OpacityAt(t0 + ivec2(0, 1), n.z), OpacityAt(t0 + ivec2(1, 1), n.z), fr.x), fr.y);
  return exp(-u_kappa * sum);
}
float Shadow(vec3 p, float bias) { return BodyLit(p, bias) * HairTransmittance(p); }
)";

// Pass 3: Kajiya-Kay shading (Radiance and StrandOpacity from
// hair_shading.h) of every strand fragment, accumulated with weights that
// favour the strands nearest the eye.
inline constexpr const char* kHairShade = R"(
// Per pixel, five words: weighted radiance r, g, b; one word holding two
// 16-bit sums, optical depth | weight; and that word's carry counts (AddPair).
layout(std430, binding = 4) buffer Accum { uint accum[]; };
layout(binding = 0) uniform sampler2D u_body_depth;
layout(binding = 2) uniform sampler2D u_body_color;  // alpha: the body's coverage
uniform float u_layer;   // depth over which weights fall by e, m
uniform float u_zref;    // view depth of the nearest hair in the frame, m
// Two 16-bit sums share one word, so a fragment costs four atomics, not
// five. Each add is below 2^16 per half; when the low half wraps (its carry
// lands in the high half) or the whole word wraps, the add counts it in the
// carry word (low half: low carries, high half: word wraps). A counter wraps
// floor(total / 2^16) times whatever the order of the adds, so the decoded
// sums are exact and order-independent.
void AddPair(int word, int carry_word, uint add) {
  uint prev = atomicAdd(accum[word], add);
  uint low_carry = (prev & 0xFFFFu) + (add & 0xFFFFu) > 0xFFFFu ? 1u : 0u;
  uint wrap = prev > 0xFFFFFFFFu - add ? 0x10000u : 0u;
  if ((low_carry | wrap) != 0u) atomicAdd(accum[carry_word], low_carry | wrap);
}
// Shading is evaluated once at each end of the segment (it is a few pixels
// long) and interpolated along it; the per-pixel work is coverage and sums.
vec3 g_io0, g_io1;
float g_weight0, g_weight1;  // depth weights at the ends, interpolated along the segment
// Weights fall off with depth, so the nearest strands of a pixel dominate;
// only ratios matter, so a frame-wide reference depth serves every pixel.
// The floor keeps far-behind hair from rounding to nothing (or to one
// colour channel) where it is all a pixel sees.
float DepthWeight(float zview) { return max(exp(-max(0.0, zview - u_zref) / u_layer), 1e-3); }
void ShadeSegment(float za, float zb) {
  g_weight0 = DepthWeight(za);
  g_weight1 = DepthWeight(zb);
  // One shadow lookup per segment, at its middle: a segment (~5 mm) is about
  // two opacity-map texels long, and the lookup is bilinear.
  float shadow = Shadow(0.5 * (g_p0 + g_p1), 0.004);
  g_io0 = Radiance(g_strand.rgb, g_p0, g_t0, g_w0, shadow);
  g_io1 = Radiance(g_strand.rgb, g_p1, g_t1, g_w1, shadow);
}
void Shade(ivec2 pix, float t, float depth01, float zview, float cov) {
  // The body hides hair only where it covers the whole pixel: on its
  // anti-aliased silhouette the hair behind is drawn (over the body's
  // share, a pixel's error), not hidden (which let the background show
  // through as a light rim against dark hair).
  if (depth01 > texelFetch(u_body_depth, pix, 0).r && texelFetch(u_body_color, pix, 0).a >= 1.0)
    return;
  int idx = pix.y * int(u_viewport.x) + pix.x;
  float f = mix(g_w0, g_w1, t);
  float alpha = StrandOpacity(f) * cov;
  vec3 io = mix(g_io0, g_io1, t);
  float w = alpha * mix(g_weight0, g_weight1, t) * 1048576.0;
  atomicAdd(accum[idx * 5 + 0], uint(w * io.r));
  atomicAdd(accum[idx * 5 + 1], uint(w * io.g));
  atomicAdd(accum[idx * 5 + 2], uint(w * io.b));
  // Weight at 1/16 of the radiance's scale (each add below 2^16) and optical
  // depth * 4096 (below 2^16 for alpha <= 0.999).
  uint wq = uint(w / 16.0 + 0.5), od = uint(-log(1.0 - min(alpha, 0.999)) * 4096.0);
  AddPair(idx * 5 + 3, idx * 5 + 4, wq | (od << 16));
}
#define SEGMENT_BEGIN() ShadeSegment(za, zb)
#define FRAGMENT(pix, t, depth01, zview, cov) Shade(pix, t, depth01, zview, cov)
)";

// Pass 4: hair over body and background; sRGB (ToSrgb from srgb.h); rows
// top to bottom.
inline constexpr const char* kComposite = R"(
layout(local_size_x = 8, local_size_y = 8) in;
layout(std430, binding = 4) readonly buffer AccumR { uint accum[]; };
layout(std430, binding = 5) writeonly buffer Out { uint out_rgba[]; };
layout(binding = 2) uniform sampler2D u_body_color;   // ambient, linear RGB premultiplied by alpha = body coverage
layout(binding = 3) uniform sampler2D u_body_direct;  // direct light under the body's own shadow, premultiplied
layout(binding = 0) uniform sampler2D u_body_depth;
uniform ivec2 u_size;
uniform vec3 u_background;
uniform bool u_transparent;  // RenderScene::transparent: alpha the coverage, colour straight
uniform mat4 u_inv_view_proj;
uniform vec3 u_light_dir;    // towards the light, unit
// As BodyUnder (strand_lighting.h): the body's ambient light, and its
// direct light times the hair's transmittance at the body's point, 2 mm
// towards the light (so hair lying on the skin still darkens it).
vec3 BodyUnder(ivec2 p, vec4 ambient) {
  if (ambient.a <= 0.0) return ambient.rgb;
  vec3 direct = texelFetch(u_body_direct, p, 0).rgb;
  float depth = texelFetch(u_body_depth, p, 0).r;
  vec4 w = u_inv_view_proj * vec4((vec2(p) + 0.5) / vec2(u_size) * 2.0 - 1.0, depth * 2.0 - 1.0, 1.0);
  return ambient.rgb + direct * HairTransmittance(w.xyz / w.w + u_light_dir * 0.002);
}
void main() {
  ivec2 p = ivec2(gl_GlobalInvocationID.xy);
  if (p.x >= u_size.x || p.y >= u_size.y) return;
  int idx = p.y * u_size.x + p.x;
  vec4 body = texelFetch(u_body_color, p, 0);
  vec3 bg = u_transparent ? vec3(0.0) : u_background;
  vec3 under = bg * (1.0 - body.a) + BodyUnder(p, body);  // premultiplied: the MSAA mean
  // The pair: low = (word & 0xFFFF) + 2^16 low carries, high =
  // (word >> 16) + 2^16 word wraps - low carries.
  uint word = accum[idx * 5 + 3], carries = accum[idx * 5 + 4];
  float w = 16.0 * (float(word & 0xFFFFu) + 65536.0 * float(carries & 0xFFFFu));
  float od = float(word >> 16) + 65536.0 * float(carries >> 16) - float(carries & 0xFFFFu);
  vec3 hair = w > 0.0 ? vec3(float(accum[idx * 5]), float(accum[idx * 5 + 1]), float(accum[idx * 5 + 2])) / w : vec3(0.0);
  float trans = exp(-od / 4096.0);
  float alpha = u_transparent ? 1.0 - (1.0 - body.a) * trans : 1.0;
  vec3 c = ToSrgb((hair * (1.0 - trans) + under * trans) * (alpha > 0.0 ? 1.0 / alpha : 0.0));
  uvec3 q = uvec3(c * 255.0 + 0.5);
  uint a = uint(clamp(alpha, 0.0, 1.0) * 255.0 + 0.5);
  int row = u_size.y - 1 - p.y;
  out_rgba[row * u_size.x + p.x] = q.r | (q.g << 8) | (q.b << 16) | (a << 24);
}
)";

// Body: depth from the light, and lit and shadowed from the camera.
inline constexpr const char* kBodyVertex = R"(
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
uniform mat4 u_mvp;
out vec3 v_pos;
out vec3 v_normal;
void main() {
  v_pos = a_pos;
  v_normal = a_normal;
  gl_Position = u_mvp * vec4(a_pos, 1.0);
}
)";
inline constexpr const char* kBodyDepthFragment = R"(
void main() {}
)";
inline constexpr const char* kBodyFragment = R"(
in vec3 v_pos;
in vec3 v_normal;
// The light on the body in two parts that do not depend on the hair, so a
// still body is drawn once (gl_renderer.cc): ambient (alpha: coverage) and
// direct under the body's own shadow. The composite adds the direct part
// times the hair's transmittance (BodyUnder).
layout(location = 0) out vec4 o_ambient;
layout(location = 1) out vec4 o_direct;
uniform vec3 u_color;
uniform vec3 u_light_dir;
uniform vec3 u_light_color;
uniform float u_ambient;
// The body's own shadow is looked up this far out along the normal, m: 1.5
// texels of the light's depth map, so a surface does not shadow itself in
// specks where the texels are coarse (shadow acne).
uniform float u_normal_offset;
void main() {
  vec3 n = normalize(v_normal);
  vec3 l = normalize(u_light_dir);
  float lambert = max(0.0, dot(n, l));
  float lit = lambert > 0.0 ? BodyLit(v_pos + n * u_normal_offset, 0.003) : 0.0;
  o_ambient = vec4(u_color * u_ambient * (0.6 + 0.4 * max(0.0, n.y * 0.5 + 0.5)), 1.0);
  o_direct = vec4(u_color * lambert * lit * u_light_color, 1.0);
}
)";

}  // namespace hairsim::shaders
