// Regions of the hair that water or fixative is applied to.
#pragma once

#include <string>
#include <vector>

#include "hairsim/sim/math.h"
#include "hairsim/sim/status.h"

namespace hairsim {

// Named scalp sections, classified from each wisp's root position on the head.
enum class ScalpSection { kFringe, kCrown, kLeft, kRight, kBack, kNape };
inline constexpr int kScalpSectionCount = 6;
const char* ScalpSectionName(ScalpSection s);
// Parses "fringe" (or "front"), "crown", "left", "right", "back", "nape".
bool ParseScalpSection(const std::string& name, ScalpSection* out);

struct Region {
  enum class Kind { kAll, kSphere, kBox, kHalfSpace, kCone, kSection, kWisps };
  Kind kind = Kind::kAll;
  // Positions are in world coordinates, m.
  Vec3 center = Vec3::Zero();   // sphere centre
  double radius = 0.0;          // sphere radius
  Vec3 box_min = Vec3::Zero();  // box corners
  Vec3 box_max = Vec3::Zero();
  Vec3 point = Vec3::Zero();       // half-space: a point on the plane, or the cone apex
  Vec3 normal = Vec3::UnitY();     // half-space: inside is where (x - point) . normal >= 0
  Vec3 direction = Vec3::UnitZ();  // cone axis
  double half_angle = 0.3;         // cone half angle, rad
  double range = 1.0;              // cone reach from the apex, m
  // Soft edge: weight falls linearly from 1 at the boundary to 0 at this
  // distance outside it (m; rad for the cone's angle). 0 is a hard edge.
  double falloff = 0.0;
  ScalpSection section = ScalpSection::kFringe;
  std::vector<int> wisps;  // explicit wisp ids

  static Region All() { return {}; }
  static Region Sphere(const Vec3& c, double r, double falloff = 0.0);
  static Region Box(const Vec3& lo, const Vec3& hi, double falloff = 0.0);
  static Region HalfSpace(const Vec3& p, const Vec3& n, double falloff = 0.0);
  static Region Cone(const Vec3& apex, const Vec3& dir, double half_angle, double range,
                     double falloff = 0.0);
  static Region Section(ScalpSection s);
  static Region Wisps(std::vector<int> ids);
};

// Checks the region's fields; wisp ids are checked against wisp_count.
Status ValidateRegion(const Region& region, int wisp_count);

// Weight in [0, 1] of a node at position p of a wisp with the given section.
// (kWisps is handled by the caller, which knows the wisp id.)
double RegionWeight(const Region& region, const Vec3& p, ScalpSection wisp_section);

}  // namespace hairsim
