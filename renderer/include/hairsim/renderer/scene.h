// The plain scene the GL backend draws: strand curves with per-vertex
// attributes, a body mesh, camera, light and shading parameters. No GL here,
// and nothing of the simulation beyond its StrandGeometry arrays.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "hairsim/sim/geometry.h"
#include "hairsim/sim/math.h"
#include "hairsim/sim/status.h"

namespace hairsim {

struct Camera {
  Vec3 eye = Vec3(0.0, 0.0, 1.2);  // m
  Vec3 target = Vec3(0.0, -0.1, 0.0);
  Vec3 up = Vec3::UnitY();
  double fov_y = 0.6;                          // vertical field of view, rad
  double near_plane = 0.05, far_plane = 10.0;  // m
};

enum class NamedView { kFront, kBack, kLeft, kRight, kThreeQuarter };
bool ParseNamedView(const std::string& name, NamedView* out);
const char* NamedViewName(NamedView v);
// A camera looking at `target` from `distance` metres, for a named view of a
// head facing +z (left is the person's left, +x).
Camera NamedCamera(NamedView view, const Vec3& target, double distance);
// The ray from the eye through point (x, y) of the picture (in [0, 1] from
// the top left) that `camera` draws at width / height `aspect`: the
// inverse of the renderer's view and projection. *direction is unit.
void CameraRay(const Camera& camera, double aspect, double x, double y, Vec3* origin,
               Vec3* direction);

struct Light {
  Vec3 direction = Vec3(0.4, 0.8, 0.6);  // towards the light (normalised when drawn)
  Vec3 color = Vec3(1.0, 0.97, 0.92);    // incoming light Ii, linear RGB
  double ambient = 0.5;                  // ambient light Id relative to Ii
};

// Kajiya-Kay shading per the paper, Io = (1-fa) ka Id + fa (kd <L,N'> + ks <V,R>^s) Ii,
// with Vp = [alpha, s, fa] interpolated per vertex between dry and wet, and
// light scattered into the hair's shadow (hair_shading.h).
struct HairShading {
  double alpha_dry = 0.5, alpha_wet = 0.8;  // strand opacity (self-shadowing strength)
  // How much of what lies behind it a drawn strand hides in the picture
  // (alpha is the light's: how deep the hair shadows itself). A drawn
  // strand is a bundle of hairs, nearly opaque; below alpha, its tips and
  // thin wisps would read as grey over the background.
  double opacity_dry = 0.85, opacity_wet = 0.95;
  // Share of the direct light that the hair in front blocks and scatters on
  // to a shadowed strand, tinted by the hair's albedo on the way (so hair in
  // its own shadow darkens and deepens in hue rather than turning grey;
  // the multiple scattering of dual-scattering hair models, in one term).
  double scatter = 0.35;
  double shininess_dry = 40.0, shininess_wet = 160.0;  // specular exponent s
  double fa_dry = 0.6, fa_wet = 0.85;                  // share of directly lit reflection
  double kd = 0.9;                                     // diffuse coefficient
  double ks_dry = 0.18, ks_wet = 0.55;                 // colourless specular coefficient
  double wet_darkening = 0.45;                         // albedo multiplier is 1 - this * f
  // Drawn width / strand diameter: each rendered strand stands for about ten
  // real hairs (9,680 strands for a head of ~100,000), so it covers as much.
  double width_scale = 8.0;
  // A strand narrows over the last `taper` of its length to `tip_width` of
  // its width (as hair tips thin out; thinner than a pixel, it fades).
  double taper = 0.25, tip_width = 0.3;
};

struct BodyMesh {
  std::vector<float> position;          // 3 per vertex, m
  std::vector<float> normal;            // 3 per vertex
  std::vector<uint32_t> index;          // 3 per triangle, clockwise seen from outside
                                        // (the renderer culls the other side)
  Vec3 color = Vec3(0.78, 0.58, 0.48);  // skin albedo, linear RGB
};

struct RenderScene {
  const StrandGeometry* strands = nullptr;  // may be null: body only
  BodyMesh body;
  Camera camera;
  Light light;
  HairShading shading;
  Vec3 background = Vec3(0.93, 0.93, 0.95);  // linear RGB
  // No background: alpha is the coverage of hair and body, and colour is
  // straight (not premultiplied), as PNG stores it; `background` is unused.
  bool transparent = false;
  int width = 640, height = 480;  // pixels
  bool shadows = true;
  // Opacity shadow map resolution, texels a side (the body's own depth
  // map from the light is twice as fine: its shadow is hard-edged).
  // Opacity shadows are soft: at 640x480 the figure-5 frame looks the same
  // at 128 as at 512 (a texel is ~1 cm, a wisp's width), at a fraction of
  // the cost on llvmpipe (docs/PERFORMANCE.md).
  int shadow_size = 128;
  int shadow_slices = 16;  // opacity map layers along the light
  // Strand level of detail. A wisp's strands are taken in aligned groups of
  // k (a power of two, at most this): a group whose strands are all drawn
  // under 1/k of a pixel wide is drawn as its first strand, k times as
  // wide, and the others not at all: the wisp covers the same area with 1/k
  // of its strands (figure 5 at 640x480: strands ~0.35 px wide, k = 2;
  // docs/PERFORMANCE.md). Strands near the camera
  // (close-ups) are all drawn, and wisps of one strand always; a wisp's
  // interpolated children only where its own strands are a pixel wide or
  // more. 1: every strand and child, always.
  int max_strand_stride = 4;
};

// The radius each strand is drawn with under max_strand_stride (see
// there), from each strand's radius and its widest drawn width in pixels,
// wisps of strands_per_wisp consecutive strands, the last
// children_per_wisp of them interpolated children (StrandGeometry); 0: not
// drawn. A wisp's children are drawn only where its own strands are all
// a pixel wide or more (close-ups, where the scalp between wisps shows;
// farther away they would add fragments the wisps' own strands already
// blend over), or where max_stride is 1. Returns the largest group drawn
// as one strand (1: none).
int StrandLevelOfDetail(const std::vector<float>& radius, const std::vector<float>& width_px,
                        int strands_per_wisp, int children_per_wisp, int max_stride,
                        std::vector<float>* draw_radius);

// The radius each strand is drawn with into the opacity map, from the
// camera's draw_radius (StrandLevelOfDetail): of each wisp's drawn strands,
// one of every two in order, as wide as the pair (the odd one out as it
// is); the others not at all. A strand splats opacity in proportion to its
// width (thinner than a texel: its coverage; wider: its area), so the map
// holds the same opacity from half the segments.
void LightLevelOfDetail(const std::vector<float>& draw_radius, int strands_per_wisp,
                        std::vector<float>* light_radius);

// Width in pixels scene's camera draws a strand of `radius` (m) with at
// view depth `depth` (m): the level of detail's measure.
float StrandWidthPx(const RenderScene& scene, float radius, float depth);

// How far a wisp's strands and children may lie from its skeleton's nodes,
// m: its dry radius with the strands' wander and frizz (~1.3 cm in figure
// 5), and more for children reaching toward neighbouring roots.
inline constexpr double kChildReach = 0.03;

// Whether the level of detail may draw any interpolated children of hair
// whose skeleton nodes are `points` (m, world), strands of `radius`:
// max_strand_stride 1, or such a strand kChildReach nearer than the
// nearest node drawn a pixel wide or more. A caller builds children's
// geometry only then (StrandLevelOfDetail still decides wisp by wisp).
bool MayDrawChildren(const RenderScene& scene, float radius, const std::vector<Vec3>& points);

// Per wisp of hair whose skeleton nodes are `points` (nodes_per_wisp a
// wisp, m, world), strands of `radius`, strands_per_wisp own strands a
// wisp: a stride k (a power of two) such that the level of detail draws
// none of the wisp's strands but every k-th from its first, and no
// children when k > 1 (StrandLevelOfDetail groups at least k of them:
// k strands as wide as the wisp's nearest node, less kChildReach, allows,
// are under a pixel together). A caller builds only those
// (BuildStrandGeometry's wisp_stride).
void WispStrides(const RenderScene& scene, float radius, const std::vector<Vec3>& points,
                 int nodes_per_wisp, int strands_per_wisp, std::vector<int>* stride);

// Checks sizes (1..4096), finite camera and light; the message names the field.
Status ValidateScene(const RenderScene& scene);

// RGBA8 image, rows top to bottom.
struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;
};

}  // namespace hairsim
