#include "region_spec.h"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <vector>

namespace hairsim {
namespace {

// `n` comma-separated numbers (any count when n is 0).
bool Numbers(const std::string& s, size_t n, const std::string& what, std::vector<double>* out,
             std::string* error) {
  out->clear();
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0') {
      *error = what + ": not a number: '" + item.substr(0, 32) + "'";
      return false;
    }
    out->push_back(v);
  }
  if ((n != 0 && out->size() != n) || out->empty()) {
    *error = what + ": expected " + (n ? std::to_string(n) : std::string("some")) +
             " comma-separated numbers";
    return false;
  }
  return true;
}

void Set(const std::vector<double>& v, size_t at, v1::Vec3* out) {
  out->set_x(v[at]);
  out->set_y(v[at + 1]);
  out->set_z(v[at + 2]);
}

}  // namespace

bool ParseRegionSpec(const std::string& spec, v1::Region* r, std::string* error) {
  const size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon),
                    rest = colon == std::string::npos ? "" : spec.substr(colon + 1);
  std::vector<double> v;
  if (kind == "all") {
    r->mutable_all();
  } else if (kind == "sphere") {
    if (!Numbers(rest, 4, "--region sphere", &v, error)) return false;
    Set(v, 0, r->mutable_sphere()->mutable_center());
    r->mutable_sphere()->set_radius(v[3]);
  } else if (kind == "box") {
    if (!Numbers(rest, 6, "--region box", &v, error)) return false;
    Set(v, 0, r->mutable_box()->mutable_min());
    Set(v, 3, r->mutable_box()->mutable_max());
  } else if (kind == "half") {
    if (!Numbers(rest, 6, "--region half", &v, error)) return false;
    Set(v, 0, r->mutable_half_space()->mutable_point());
    Set(v, 3, r->mutable_half_space()->mutable_normal());
  } else if (kind == "cone") {
    if (!Numbers(rest, 8, "--region cone", &v, error)) return false;
    Set(v, 0, r->mutable_cone()->mutable_origin());
    Set(v, 3, r->mutable_cone()->mutable_direction());
    r->mutable_cone()->set_half_angle(v[6]);
    r->mutable_cone()->set_range(v[7]);
  } else if (kind == "section") {
    r->set_section(rest);
  } else if (kind == "brush") {
    const size_t comma = rest.find(',');
    if (comma == std::string::npos || comma == 0) {
      *error = "--region brush: VIEW,X,Y,R";
      return false;
    }
    if (!Numbers(rest.substr(comma + 1), 3, "--region brush", &v, error)) return false;
    r->mutable_brush()->mutable_camera()->set_view(rest.substr(0, comma));
    r->mutable_brush()->set_x(v[0]);
    r->mutable_brush()->set_y(v[1]);
    r->mutable_brush()->set_radius(v[2]);
  } else if (kind == "wisps") {
    if (!Numbers(rest, 0, "--region wisps", &v, error)) return false;
    for (double d : v) {
      // Whole and in int range: a cast of 1e99 or 2.5 would send another id.
      if (!(d == std::floor(d)) || d < INT32_MIN || d > INT32_MAX) {
        *error = "--region wisps: ids must be whole numbers";
        return false;
      }
      r->mutable_wisps()->add_ids(static_cast<int>(d));
    }
  } else {
    *error = "--region: unknown kind '" + kind.substr(0, 32) +
             "' (all, sphere, box, half, cone, section, wisps, brush)";
    return false;
  }
  return true;
}

}  // namespace hairsim
