#include "convert.h"

#include <cmath>

namespace hairsim {

grpc::Status ToGrpc(const Status& s) {
  using C = grpc::StatusCode;
  C code = C::UNKNOWN;
  switch (s.code()) {
    case StatusCode::kOk:
      return grpc::Status::OK;
    case StatusCode::kInvalidArgument:
      code = C::INVALID_ARGUMENT;
      break;
    case StatusCode::kNotFound:
      code = C::NOT_FOUND;
      break;
    case StatusCode::kResourceExhausted:
      code = C::RESOURCE_EXHAUSTED;
      break;
    case StatusCode::kFailedPrecondition:
      code = C::FAILED_PRECONDITION;
      break;
    case StatusCode::kInternal:
      code = C::INTERNAL;
      break;
    case StatusCode::kUnavailable:
      code = C::UNAVAILABLE;
      break;
    case StatusCode::kAlreadyExists:
      code = C::ALREADY_EXISTS;
      break;
    case StatusCode::kDeadlineExceeded:
      code = C::DEADLINE_EXCEEDED;
      break;
    case StatusCode::kCancelled:
      code = C::CANCELLED;
      break;
  }
  return {code, s.message()};
}

static Vec3 V(const pb::Vec3& v) {
  return {v.x(), v.y(), v.z()};
}
static void V(const Vec3& v, pb::Vec3* out) {
  out->set_x(v.x());
  out->set_y(v.y());
  out->set_z(v.z());
}
static Status Finite(const Vec3& v, const std::string& field) {
  return v.allFinite() ? Status::Ok() : InvalidArgument(field + ": must be finite");
}

Status GroomFromProto(const pb::Groom& in, uint64_t seed, GroomDef* out) {
  const std::string preset = in.preset().empty() ? "figure5" : in.preset();
  Status s = GroomPreset(preset, seed, out);
  if (!s.ok()) return InvalidArgument("groom." + s.message());
  if (in.has_wisp_count()) out->wisp_count = in.wisp_count();
  if (in.has_strands_per_wisp()) out->strands_per_wisp = in.strands_per_wisp();
  if (in.has_nodes_per_skeleton()) out->nodes_per_skeleton = in.nodes_per_skeleton();
  if (in.has_length()) out->length = in.length();
  if (in.has_curl_radius()) out->curl_radius = in.curl_radius();
  if (in.has_curl_period()) out->curl_period = in.curl_period();
  if (in.has_color()) out->color = V(in.color());
  return ValidateGroomDef(*out);
}

void GroomToProto(const GroomDef& g, const std::string& preset, pb::Groom* out) {
  out->set_preset(preset);
  out->set_wisp_count(g.wisp_count);
  out->set_strands_per_wisp(g.strands_per_wisp);
  out->set_nodes_per_skeleton(g.nodes_per_skeleton);
  out->set_length(g.length);
  out->set_curl_radius(g.curl_radius);
  out->set_curl_period(g.curl_period);
  V(g.color, out->mutable_color());
}

Status RegionFromProto(const pb::Region& in, Region* out) {
  Region r;
  switch (in.shape_case()) {
    case pb::Region::kAll:
      break;
    case pb::Region::kSphere:
      r = Region::Sphere(V(in.sphere().center()), in.sphere().radius());
      break;
    case pb::Region::kBox:
      r = Region::Box(V(in.box().min()), V(in.box().max()));
      break;
    case pb::Region::kHalfSpace:
      r = Region::HalfSpace(V(in.half_space().point()), V(in.half_space().normal()));
      break;
    case pb::Region::kCone:
      r = Region::Cone(V(in.cone().origin()), V(in.cone().direction()), in.cone().half_angle(),
                       in.cone().range());
      break;
    case pb::Region::kSection: {
      ScalpSection s;
      if (!ParseScalpSection(in.section(), &s))
        return InvalidArgument("region.section: unknown section '" + in.section() +
                               "' (fringe, crown, left, right, back, nape)");
      r = Region::Section(s);
      break;
    }
    case pb::Region::kWisps:
      r = Region::Wisps(std::vector<int>(in.wisps().ids().begin(), in.wisps().ids().end()));
      break;
    case pb::Region::SHAPE_NOT_SET:
      return InvalidArgument("region: no shape set");
  }
  r.falloff = in.falloff();
  *out = r;
  return Status::Ok();
}

Status MergeEnvironment(const pb::Environment& in, Environment* env) {
  Environment e = *env;
  if (in.has_gravity()) e.gravity = V(in.gravity());
  if (in.has_humidity()) e.humidity = in.humidity();
  if (in.has_temperature()) e.temperature = in.temperature();
  const pb::Wind& w = in.wind();
  if (w.has_direction()) e.wind.direction = V(w.direction());
  if (w.has_speed()) e.wind.speed = w.speed();
  if (w.has_gust_amplitude()) e.wind.gust_amplitude = w.gust_amplitude();
  if (w.has_gust_frequency()) e.wind.gust_frequency = w.gust_frequency();
  if (w.has_turbulence()) e.wind.turbulence = w.turbulence();
  if (w.has_turbulence_scale()) e.wind.turbulence_scale = w.turbulence_scale();
  if (w.has_seed()) e.wind.seed = w.seed();
  const pb::Dryer& d = in.dryer();
  if (d.has_on()) e.dryer.on = d.on();
  if (d.has_origin()) e.dryer.origin = V(d.origin());
  if (d.has_direction()) e.dryer.direction = V(d.direction());
  if (d.has_half_angle()) e.dryer.half_angle = d.half_angle();
  if (d.has_range()) e.dryer.range = d.range();
  if (d.has_speed()) e.dryer.speed = d.speed();
  if (d.has_temperature()) e.dryer.temperature = d.temperature();
  if (Status s = ValidateEnvironment(e); !s.ok()) return s;
  *env = e;
  return Status::Ok();
}

void EnvironmentToProto(const Environment& e, pb::Environment* out) {
  V(e.gravity, out->mutable_gravity());
  out->set_humidity(e.humidity);
  out->set_temperature(e.temperature);
  pb::Wind* w = out->mutable_wind();
  V(e.wind.direction, w->mutable_direction());
  w->set_speed(e.wind.speed);
  w->set_gust_amplitude(e.wind.gust_amplitude);
  w->set_gust_frequency(e.wind.gust_frequency);
  w->set_turbulence(e.wind.turbulence);
  w->set_turbulence_scale(e.wind.turbulence_scale);
  w->set_seed(e.wind.seed);
  pb::Dryer* d = out->mutable_dryer();
  d->set_on(e.dryer.on);
  V(e.dryer.origin, d->mutable_origin());
  V(e.dryer.direction, d->mutable_direction());
  d->set_half_angle(e.dryer.half_angle);
  d->set_range(e.dryer.range);
  d->set_speed(e.dryer.speed);
  d->set_temperature(e.dryer.temperature);
}

void SessionToProto(const SessionEntry& e, const std::string& pod, pb::Session* out) {
  out->set_name(e.Name());
  GroomToProto(e.model.groom, e.preset, out->mutable_groom());
  out->set_seed(e.model.groom.seed);
  out->set_wisps(e.model.nwisp);
  out->set_strands(e.model.nwisp * e.model.nstrand);
  out->set_nodes(e.model.NodeCount());
  out->set_simulated_time(e.state.time);
  out->set_steps(e.state.steps);
  out->set_bonds(static_cast<int>(e.state.bonds.size()));
  double f = 0, g = 0;
  for (int n = 0; n < e.model.NodeCount(); ++n) f += e.state.wetness[n], g += e.state.fixative[n];
  out->set_mean_wetness(f / std::max(1, e.model.NodeCount()));
  out->set_mean_fixative(g / std::max(1, e.model.NodeCount()));
  EnvironmentToProto(e.state.env, out->mutable_environment());
  out->set_pod(pod);
}

Status RenderOptionsFromProto(const pb::RenderOptions& in, RenderRequest* out) {
  RenderScene& sc = out->scene;
  sc.width = in.width() == 0 ? 640 : in.width();
  sc.height = in.height() == 0 ? 480 : in.height();
  if (in.width() < 0) return InvalidArgument("options.width: must be positive");
  if (in.height() < 0) return InvalidArgument("options.height: must be positive");
  if (in.has_shadows()) sc.shadows = in.shadows();
  if (in.has_max_strand_stride()) sc.max_strand_stride = in.max_strand_stride();
  const pb::Camera& c = in.camera();
  const double distance = c.distance() == 0 ? 1.2 : c.distance();
  if (!std::isfinite(distance) || distance < 0.1 || distance > 20)
    return InvalidArgument("options.camera.distance: must be in [0.1, 20] m");
  const Vec3 target(0.0, -0.1, 0.0);
  switch (c.kind_case()) {
    case pb::Camera::KIND_NOT_SET:
      sc.camera = NamedCamera(NamedView::kFront, target, distance);
      break;
    case pb::Camera::kView: {
      NamedView v;
      if (!ParseNamedView(c.view(), &v))
        return InvalidArgument("options.camera.view: unknown view '" + c.view() +
                               "' (front, back, left, right, three-quarter)");
      sc.camera = NamedCamera(v, target, distance);
      break;
    }
    case pb::Camera::kLookAt: {
      const auto& l = c.look_at();
      sc.camera.eye = V(l.eye());
      sc.camera.target = V(l.target());
      sc.camera.up = l.has_up() ? V(l.up()) : Vec3::UnitY();
      sc.camera.fov_y = l.fov_y() == 0 ? 0.6 : l.fov_y();
      for (auto [v, f] :
           {std::pair{sc.camera.eye, "eye"}, {sc.camera.target, "target"}, {sc.camera.up, "up"}})
        if (Status s = Finite(v, std::string("options.camera.look_at.") + f); !s.ok()) return s;
      break;
    }
  }
  out->encoding = in.encoding() == pb::ENCODING_UNSPECIFIED ? pb::PNG : in.encoding();
  if (!pb::Encoding_IsValid(out->encoding))
    return InvalidArgument("options.encoding: unknown encoding");
  if (out->encoding == pb::JPEG) {
    out->quality = in.quality() == 0 ? 85 : in.quality();
    if (out->quality < 1 || out->quality > 100)
      return InvalidArgument("options.quality: JPEG quality must be in [1, 100]");
  } else if (out->encoding == pb::PNG) {
    out->quality = in.quality();
    if (in.quality() == 0) out->quality = 1;
    if (out->quality < 0 || out->quality > 9)
      return InvalidArgument("options.quality: PNG compression level must be in [0, 9]");
  }
  if (Status s = ValidateScene(sc); !s.ok()) return InvalidArgument("options." + s.message());
  return Status::Ok();
}

}  // namespace hairsim
