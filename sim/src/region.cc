#include "hairsim/sim/region.h"

#include <cmath>

namespace hairsim {

const char* ScalpSectionName(ScalpSection s) {
  switch (s) {
    case ScalpSection::kFringe:
      return "fringe";
    case ScalpSection::kCrown:
      return "crown";
    case ScalpSection::kLeft:
      return "left";
    case ScalpSection::kRight:
      return "right";
    case ScalpSection::kBack:
      return "back";
    case ScalpSection::kNape:
      return "nape";
  }
  return "?";
}

bool ParseScalpSection(const std::string& name, ScalpSection* out) {
  for (int i = 0; i < kScalpSectionCount; ++i) {
    const auto s = static_cast<ScalpSection>(i);
    if (name == ScalpSectionName(s)) {
      *out = s;
      return true;
    }
  }
  if (name == "front") {
    *out = ScalpSection::kFringe;
    return true;
  }
  return false;
}

Region Region::Sphere(const Vec3& c, double r, double falloff) {
  Region g;
  g.kind = Kind::kSphere;
  g.center = c;
  g.radius = r;
  g.falloff = falloff;
  return g;
}
Region Region::Box(const Vec3& lo, const Vec3& hi, double falloff) {
  Region g;
  g.kind = Kind::kBox;
  g.box_min = lo;
  g.box_max = hi;
  g.falloff = falloff;
  return g;
}
Region Region::HalfSpace(const Vec3& p, const Vec3& n, double falloff) {
  Region g;
  g.kind = Kind::kHalfSpace;
  g.point = p;
  g.normal = n;
  g.falloff = falloff;
  return g;
}
Region Region::Cone(const Vec3& apex, const Vec3& dir, double half_angle, double range,
                    double falloff) {
  Region g;
  g.kind = Kind::kCone;
  g.point = apex;
  g.direction = dir;
  g.half_angle = half_angle;
  g.range = range;
  g.falloff = falloff;
  return g;
}
Region Region::Section(ScalpSection s) {
  Region g;
  g.kind = Kind::kSection;
  g.section = s;
  return g;
}
Region Region::Wisps(std::vector<int> ids) {
  Region g;
  g.kind = Kind::kWisps;
  g.wisps = std::move(ids);
  return g;
}

Status ValidateRegion(const Region& g, int wisp_count) {
  if (!std::isfinite(g.falloff) || g.falloff < 0.0 || g.falloff > 10.0)
    return InvalidArgument("region.falloff: must be in [0, 10]");
  switch (g.kind) {
    case Region::Kind::kAll:
      return Status::Ok();
    case Region::Kind::kSphere:
      if (!g.center.allFinite()) return InvalidArgument("region.sphere.center: must be finite");
      if (!std::isfinite(g.radius) || g.radius <= 0.0 || g.radius > 10.0)
        return InvalidArgument("region.sphere.radius: must be in (0, 10] m");
      return Status::Ok();
    case Region::Kind::kBox:
      if (!g.box_min.allFinite() || !g.box_max.allFinite())
        return InvalidArgument("region.box: corners must be finite");
      if ((g.box_max - g.box_min).minCoeff() <= 0.0)
        return InvalidArgument("region.box: max must exceed min on every axis (empty box)");
      return Status::Ok();
    case Region::Kind::kHalfSpace:
      if (!g.point.allFinite()) return InvalidArgument("region.half_space.point: must be finite");
      if (!g.normal.allFinite() || g.normal.norm() < 1e-9)
        return InvalidArgument("region.half_space.normal: must be a finite non-zero vector");
      return Status::Ok();
    case Region::Kind::kCone:
      if (!g.point.allFinite()) return InvalidArgument("region.cone.origin: must be finite");
      if (!g.direction.allFinite() || g.direction.norm() < 1e-9)
        return InvalidArgument("region.cone.direction: must be a finite non-zero vector");
      if (!std::isfinite(g.half_angle) || g.half_angle <= 0.0 || g.half_angle > 1.5)
        return InvalidArgument("region.cone.half_angle: must be in (0, 1.5] rad");
      if (!std::isfinite(g.range) || g.range <= 0.0 || g.range > 10.0)
        return InvalidArgument("region.cone.range: must be in (0, 10] m");
      return Status::Ok();
    case Region::Kind::kSection:
      return Status::Ok();
    case Region::Kind::kWisps:
      if (g.wisps.empty()) return InvalidArgument("region.wisps: must list at least one wisp id");
      for (int id : g.wisps)
        if (id < 0 || id >= wisp_count)
          return InvalidArgument("region.wisps: id " + std::to_string(id) + " is outside [0, " +
                                 std::to_string(wisp_count) + ")");
      return Status::Ok();
  }
  return InvalidArgument("region.kind: unknown");
}

// 1 inside, falling linearly to 0 at `falloff` beyond the boundary.
static double Soft(double outside, double falloff) {
  if (outside <= 0.0) return 1.0;
  if (falloff <= 0.0) return 0.0;
  return std::max(0.0, 1.0 - outside / falloff);
}

double RegionWeight(const Region& g, const Vec3& p, ScalpSection wisp_section) {
  switch (g.kind) {
    case Region::Kind::kAll:
      return 1.0;
    case Region::Kind::kSphere:
      return Soft((p - g.center).norm() - g.radius, g.falloff);
    case Region::Kind::kBox: {
      const Vec3 out = (g.box_min - p).cwiseMax(p - g.box_max).cwiseMax(0.0);
      return Soft(out.norm(), g.falloff);
    }
    case Region::Kind::kHalfSpace:
      return Soft(-(p - g.point).dot(g.normal.normalized()), g.falloff);
    case Region::Kind::kCone: {
      const Vec3 axis = g.direction.normalized();
      const Vec3 rel = p - g.point;
      const double along = rel.dot(axis);
      if (along <= 0.0 || along > g.range) return 0.0;
      const double angle = std::atan2((rel - along * axis).norm(), along);
      return Soft(angle - g.half_angle, g.falloff);
    }
    case Region::Kind::kSection:
      return wisp_section == g.section ? 1.0 : 0.0;
    case Region::Kind::kWisps:
      return 0.0;
  }
  return 0.0;
}

}  // namespace hairsim
