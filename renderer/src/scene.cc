#include "hairsim/renderer/scene.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hairsim {

bool ParseNamedView(const std::string& name, NamedView* out) {
  static const char* kNames[] = {"front", "back", "left", "right", "three-quarter"};
  for (int i = 0; i < 5; ++i)
    if (name == kNames[i]) {
      *out = static_cast<NamedView>(i);
      return true;
    }
  if (name == "three_quarter") {
    *out = NamedView::kThreeQuarter;
    return true;
  }
  return false;
}

const char* NamedViewName(NamedView v) {
  switch (v) {
    case NamedView::kFront:
      return "front";
    case NamedView::kBack:
      return "back";
    case NamedView::kLeft:
      return "left";
    case NamedView::kRight:
      return "right";
    case NamedView::kThreeQuarter:
      return "three-quarter";
  }
  return "?";
}

Camera NamedCamera(NamedView view, const Vec3& target, double distance) {
  Vec3 dir = Vec3::UnitZ();
  switch (view) {
    case NamedView::kFront:
      dir = Vec3(0, 0, 1);
      break;
    case NamedView::kBack:
      dir = Vec3(0, 0, -1);
      break;
    case NamedView::kLeft:
      dir = Vec3(1, 0, 0);
      break;  // the person's left side
    case NamedView::kRight:
      dir = Vec3(-1, 0, 0);
      break;
    case NamedView::kThreeQuarter:
      dir = Vec3(0.6, 0.0, 0.8);
      break;
  }
  Camera c;
  c.target = target;
  c.eye = target + distance * (dir + Vec3(0, 0.15, 0)).normalized();
  return c;
}

void CameraRay(const Camera& c, double aspect, double x, double y, Vec3* origin, Vec3* direction) {
  // The view's axes as the renderer's LookAt builds them.
  const Vec3 f = (c.target - c.eye).normalized();
  const Vec3 s = f.cross(c.up).normalized();
  const Vec3 u = s.cross(f);
  const double t = std::tan(0.5 * c.fov_y);
  const double ndc_x = 2.0 * x - 1.0, ndc_y = 1.0 - 2.0 * y;  // image rows run down
  *origin = c.eye;
  *direction = (f + ndc_x * t * aspect * s + ndc_y * t * u).normalized();
}

Status ValidateScene(const RenderScene& s) {
  if (s.width < 1 || s.width > 4096) return InvalidArgument("width: must be in [1, 4096]");
  if (s.height < 1 || s.height > 4096) return InvalidArgument("height: must be in [1, 4096]");
  const Camera& c = s.camera;
  if (!c.eye.allFinite() || !c.target.allFinite() || !c.up.allFinite())
    return InvalidArgument("camera: eye, target and up must be finite");
  if ((c.eye - c.target).norm() < 1e-6) return InvalidArgument("camera: eye equals target");
  if (c.up.cross(c.target - c.eye).norm() < 1e-9)
    return InvalidArgument("camera.up: must not be parallel to the view direction");
  if (!std::isfinite(c.fov_y) || c.fov_y <= 0.01 || c.fov_y >= 3.0)
    return InvalidArgument("camera.fov_y: must be in (0.01, 3) rad");
  if (!(c.near_plane > 0) || !(c.far_plane > c.near_plane) || !std::isfinite(c.far_plane))
    return InvalidArgument("camera: need 0 < near_plane < far_plane");
  if (!s.light.direction.allFinite() || s.light.direction.norm() < 1e-9)
    return InvalidArgument("light.direction: must be a finite non-zero vector");
  if (!s.background.allFinite()) return InvalidArgument("background: must be finite");
  if (s.shadow_size < 16 || s.shadow_size > 4096)
    return InvalidArgument("shadow_size: must be in [16, 4096]");
  if (s.shadow_slices < 1 || s.shadow_slices > 64)
    return InvalidArgument("shadow_slices: must be in [1, 64]");
  if (s.max_strand_stride < 1 || s.max_strand_stride > 64)
    return InvalidArgument("max_strand_stride: must be in [1, 64]");
  return Status::Ok();
}

float StrandWidthPx(const RenderScene& scene, float radius, float depth) {
  const double px_per_m = 0.5 * scene.height / std::tan(0.5 * scene.camera.fov_y);
  return static_cast<float>(2.0 * radius * scene.shading.width_scale * px_per_m) / depth;
}

void WispStrides(const RenderScene& scene, float radius, const std::vector<Vec3>& points,
                 int nodes_per_wisp, int strands_per_wisp, std::vector<int>* stride) {
  const Camera& cam = scene.camera;
  const Vec3 fwd = (cam.target - cam.eye).normalized();
  int largest = 1;  // StrandLevelOfDetail's largest group
  while (2 * largest <= std::min(scene.max_strand_stride, strands_per_wisp)) largest *= 2;
  const int wisps = nodes_per_wisp > 0 ? static_cast<int>(points.size()) / nodes_per_wisp : 0;
  stride->assign(wisps, 1);
  for (int w = 0; w < wisps; ++w) {
    double nearest = std::numeric_limits<double>::max();
    for (int i = 0; i < nodes_per_wisp; ++i)
      nearest = std::min(nearest, (points[w * nodes_per_wisp + i] - cam.eye).dot(fwd));
    nearest -= kChildReach;
    if (!(nearest > cam.near_plane)) continue;  // near or behind the eye: every strand
    const float width = StrandWidthPx(scene, radius, static_cast<float>(nearest));
    int k = largest;
    while (k > 1 && !(static_cast<float>(k) * width <= 1.0f)) k /= 2;
    (*stride)[w] = k;
  }
}

bool MayDrawChildren(const RenderScene& scene, float radius, const std::vector<Vec3>& points) {
  if (scene.max_strand_stride == 1) return true;
  const Camera& cam = scene.camera;
  const Vec3 fwd = (cam.target - cam.eye).normalized();
  double nearest = std::numeric_limits<double>::max();
  for (const Vec3& p : points) {
    const double z = (p - cam.eye).dot(fwd);
    if (z > cam.near_plane) nearest = std::min(nearest, z - kChildReach);
  }
  if (nearest == std::numeric_limits<double>::max()) return false;  // nothing in front
  const float depth = static_cast<float>(std::max(nearest, cam.near_plane));
  return StrandWidthPx(scene, radius, depth) >= 1.0f;
}

int StrandLevelOfDetail(const std::vector<float>& radius, const std::vector<float>& width_px,
                        int strands_per_wisp, int children_per_wisp, int max_stride,
                        std::vector<float>* draw_radius) {
  const int n = static_cast<int>(radius.size());
  const int per_wisp = std::clamp(strands_per_wisp, 1, std::max(n, 1));
  const int children = std::clamp(children_per_wisp, 0, per_wisp - 1);
  int k = 1;
  while (2 * k <= std::min(max_stride, per_wisp)) k *= 2;
  *draw_radius = radius;
  int largest = 1;
  // The group of `size` strands from s0 (within a run ending at `end`), or
  // its halves. Returns the largest group drawn as one strand.
  auto assign = [&](auto&& self, int s0, int size, int end) -> int {
    if (size == 1 || s0 >= end) return 1;
    float widest = 0.0f;
    for (int s = s0; s < std::min(s0 + size, end); ++s) widest = std::max(widest, width_px[s]);
    // A group past the run's last strand, or too wide: its halves instead.
    if (s0 + size > end || !(static_cast<float>(size) * widest <= 1.0f))
      return std::max(self(self, s0, size / 2, end), self(self, s0 + size / 2, size / 2, end));
    for (int s = s0 + 1; s < s0 + size; ++s) (*draw_radius)[s] = 0.0f;
    (*draw_radius)[s0] = radius[s0] * static_cast<float>(size);
    return size;
  };
  for (int w0 = 0; w0 < n; w0 += per_wisp) {
    const int end = std::min(w0 + per_wisp, n), parents_end = std::max(w0 + 1, end - children);
    int grouped = 1;
    float narrowest = std::numeric_limits<float>::max();
    for (int s0 = w0; s0 < parents_end; s0 += k)
      grouped = std::max(grouped, assign(assign, s0, k, parents_end));
    for (int s = w0; s < parents_end; ++s) narrowest = std::min(narrowest, width_px[s]);
    // Children only where the wisp's own strands are a pixel wide or more
    // (or every strand is asked for).
    if (max_stride > 1 && !(grouped == 1 && narrowest >= 1.0f)) {
      for (int s = parents_end; s < end; ++s) (*draw_radius)[s] = 0.0f;
    } else {
      for (int s0 = parents_end; s0 < end; s0 += k)
        grouped = std::max(grouped, assign(assign, s0, k, end));
    }
    largest = std::max(largest, grouped);
  }
  return largest;
}

void LightLevelOfDetail(const std::vector<float>& draw_radius, int strands_per_wisp,
                        std::vector<float>* light_radius) {
  const int n = static_cast<int>(draw_radius.size());
  const int per_wisp = std::clamp(strands_per_wisp, 1, std::max(n, 1));
  light_radius->assign(n, 0.0f);
  for (int w0 = 0; w0 < n; w0 += per_wisp) {
    int held = -1;  // a drawn strand waiting for its pair
    for (int s = w0; s < std::min(w0 + per_wisp, n); ++s) {
      if (!(draw_radius[s] > 0.0f)) continue;
      if (held < 0) {
        held = s;
        (*light_radius)[s] = draw_radius[s];
      } else {
        (*light_radius)[held] += draw_radius[s];
        held = -1;
      }
    }
  }
}

}  // namespace hairsim
