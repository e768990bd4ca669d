#include "hairsim/sim/groom.h"

#include <cmath>

namespace hairsim {

double LengthOf(HairLength length) {
  switch (length) {
    case HairLength::kShort:
      return 0.12;
    case HairLength::kMedium:
      return 0.30;
    case HairLength::kLong:
      return 0.55;
  }
  return 0.30;
}

GroomDef MakeGroomDef(HairStyle style, HairLength length, uint64_t seed) {
  GroomDef g;
  g.style = style;
  g.length = LengthOf(length);
  g.seed = seed;
  g.wisp_count = 242;
  // Curls scale with length so that a long curl spans several segments.
  g.curl_period = std::max(0.06, g.length / 5.0);
  g.curl_radius = style == HairStyle::kWavy ? 0.008 : 0.012;
  return g;
}

Status GroomPreset(const std::string& name, uint64_t seed, GroomDef* out) {
  if (name == "figure5") {
    // The paper's section 7: long red curly hair, 9,680 strands, 484 wisps.
    GroomDef g = MakeGroomDef(HairStyle::kCurly, HairLength::kLong, seed);
    g.wisp_count = 484;
    g.strands_per_wisp = 20;
    g.nodes_per_skeleton = 16;
    g.curl_radius = 0.014;
    g.curl_period = 0.11;
    g.wisp_radius = 0.007;
    g.color = Vec3(0.42, 0.09, 0.035);
    *out = g;
    return Status::Ok();
  }
  const size_t dash = name.find('-');
  if (dash != std::string::npos) {
    const std::string s = name.substr(0, dash), l = name.substr(dash + 1);
    HairStyle style;
    HairLength length;
    bool ok = true;
    if (s == "straight")
      style = HairStyle::kStraight;
    else if (s == "wavy")
      style = HairStyle::kWavy;
    else if (s == "curly")
      style = HairStyle::kCurly;
    else
      ok = false;
    if (l == "short")
      length = HairLength::kShort;
    else if (l == "medium")
      length = HairLength::kMedium;
    else if (l == "long")
      length = HairLength::kLong;
    else
      ok = false;
    if (ok) {
      *out = MakeGroomDef(style, length, seed);
      return Status::Ok();
    }
  }
  return {StatusCode::kNotFound, "preset: unknown groom preset '" + name +
                                     "' (figure5, or STYLE-LENGTH with STYLE straight|wavy|curly "
                                     "and LENGTH short|medium|long)"};
}

static bool Finite(const Vec3& v) {
  return v.allFinite();
}

Status ValidateGroomDef(const GroomDef& g) {
  if (!std::isfinite(g.length) || g.length < 0.02 || g.length > 1.5)
    return InvalidArgument("groom.length: must be in [0.02, 1.5] m");
  if (g.wisp_count < 1 || g.wisp_count > 20000)
    return InvalidArgument("groom.wisp_count: must be in [1, 20000]");
  if (g.strands_per_wisp < 1 || g.strands_per_wisp > 256)
    return InvalidArgument("groom.strands_per_wisp: must be in [1, 256]");
  if (g.children_per_wisp < 0 || g.children_per_wisp > 256)
    return InvalidArgument("groom.children_per_wisp: must be in [0, 256]");
  if (g.nodes_per_skeleton < 3 || g.nodes_per_skeleton > 64)
    return InvalidArgument("groom.nodes_per_skeleton: must be in [3, 64]");
  if (!std::isfinite(g.curl_radius) || g.curl_radius < 0.0 || g.curl_radius > 0.05)
    return InvalidArgument("groom.curl_radius: must be in [0, 0.05] m");
  if (!std::isfinite(g.curl_period) || g.curl_period < 0.01 || g.curl_period > 1.0)
    return InvalidArgument("groom.curl_period: must be in [0.01, 1] m");
  if (!std::isfinite(g.wisp_radius) || g.wisp_radius <= 0.0 || g.wisp_radius > 0.03)
    return InvalidArgument("groom.wisp_radius: must be in (0, 0.03] m");
  if (!std::isfinite(g.length_jitter) || g.length_jitter < 0.0 || g.length_jitter > 0.5)
    return InvalidArgument("groom.length_jitter: must be in [0, 0.5]");
  if (!Finite(g.color) || g.color.minCoeff() < 0.0 || g.color.maxCoeff() > 1.0)
    return InvalidArgument("groom.color: each channel must be in [0, 1]");
  if (!std::isfinite(g.color_jitter) || g.color_jitter < 0.0 || g.color_jitter > 0.5)
    return InvalidArgument("groom.color_jitter: must be in [0, 0.5]");
  return Status::Ok();
}

void SetStrandsPerWisp(int strands, GroomDef* g) {
  if (strands > 0 && g->strands_per_wisp > 0)
    g->wisp_radius *= std::sqrt(static_cast<double>(strands) / g->strands_per_wisp);
  g->strands_per_wisp = strands;
  g->children_per_wisp = strands;  // a child for every strand
}

}  // namespace hairsim
