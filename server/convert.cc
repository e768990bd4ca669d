#include "convert.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hairsim/renderer/encode.h"
#include "hairsim/sim/groom_import.h"
#include "hairsim/sim/hash.h"
#include "hairsim/sim/head_mesh.h"
#include "job_table.h"
#include "names.h"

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

// ----- Sessions -----

std::string PresetFromProto(const pb::Groom& in) {
  if (in.has_file()) return "file";
  return in.preset().empty() ? "figure5" : in.preset();
}

namespace {

// pb::UpAxis and UpAxis number the same axes alike (0: unset / kAuto).
static_assert(static_cast<int>(pb::UP_AXIS_X) == static_cast<int>(UpAxis::kX) &&
              static_cast<int>(pb::UP_AXIS_Y) == static_cast<int>(UpAxis::kY) &&
              static_cast<int>(pb::UP_AXIS_Z) == static_cast<int>(UpAxis::kZ) &&
              static_cast<int>(pb::UP_AXIS_NEG_X) == static_cast<int>(UpAxis::kNegX) &&
              static_cast<int>(pb::UP_AXIS_NEG_Y) == static_cast<int>(UpAxis::kNegY) &&
              static_cast<int>(pb::UP_AXIS_NEG_Z) == static_cast<int>(UpAxis::kNegZ));

// A file's up axis: `up` when set, else +Z for z_up, else `unset`.
Status UpFromProto(pb::UpAxis up, bool z_up, UpAxis unset, const std::string& field, UpAxis* out) {
  if (up == pb::UP_AXIS_UNSPECIFIED) {
    *out = z_up ? UpAxis::kZ : unset;
    return Status::Ok();
  }
  if (up < pb::UP_AXIS_X || up > pb::UP_AXIS_NEG_Z)
    return InvalidArgument(field + ": unknown up axis " + std::to_string(static_cast<int>(up)));
  *out = static_cast<UpAxis>(up);
  return Status::Ok();
}

Status MeshFormatFromProto(const pb::HeadMesh& in, size_t max_bytes, MeshFormat* out) {
  if (in.format() != pb::MESH_FORMAT_OBJ && in.format() != pb::MESH_FORMAT_PLY)
    return InvalidArgument("groom.head_mesh.format: required (MESH_FORMAT_OBJ or _PLY)");
  if (in.data().size() > max_bytes)
    return {StatusCode::kResourceExhausted,
            "groom.head_mesh.data: " + std::to_string(in.data().size()) + " bytes, more than the " +
                std::to_string(max_bytes >> 20) + " MiB it may take"};
  if (!(in.scale() >= 0.0 && in.scale() <= 1000.0))
    return InvalidArgument("groom.head_mesh.scale: must be in [0, 1000] m per unit");
  *out = in.format() == pb::MESH_FORMAT_OBJ ? MeshFormat::kObj : MeshFormat::kPly;
  return Status::Ok();
}

// Groom.head_mesh with no hair file: the mesh where its file puts it.
Status HeadMeshFromProto(const pb::HeadMesh& in, size_t max_bytes,
                         std::shared_ptr<const HeadMesh>* out) {
  MeshFormat format;
  if (Status s = MeshFormatFromProto(in, max_bytes, &format); !s.ok()) return s;
  FileFrame frame;
  frame.scale = in.scale();
  if (Status s = UpFromProto(in.up(), in.z_up(), UpAxis::kY, "groom.head_mesh.up", &frame.up);
      !s.ok())
    return s;
  auto mesh = std::make_shared<HeadMesh>();
  if (Status s = ReadHeadMesh(format, in.data(), frame, mesh.get()); !s.ok())
    return {s.code(), "groom.head_mesh.data: " + s.message()};
  *out = std::move(mesh);
  return Status::Ok();
}

// Groom.file (and its head_mesh): the file's strands as wisps
// (groom_import.h), on the capture's own head when it comes with one,
// placed in the hair's frame (PlaceHeadMesh).
Status GroomFromFile(const pb::Groom& in, uint64_t seed, size_t max_bytes, int64_t max_points,
                     GroomDef* out) {
  const pb::GroomFile& f = in.file();
  HairFileFormat format;
  if (Status s = HairFileFormatFromProto(f.format(), "groom.file.format", &format); !s.ok())
    return s;
  if (f.data().size() > max_bytes)
    return {StatusCode::kResourceExhausted,
            "groom.file.data: " + std::to_string(f.data().size()) + " bytes, more than the " +
                std::to_string(max_bytes >> 20) + " MiB a request may carry (UploadGroom takes " +
                std::to_string(kMaxUploadBytes >> 20) + " MiB)"};
  if (!(f.scale() >= 0.0 && f.scale() <= 1000.0))
    return InvalidArgument("groom.file.scale: must be in [0, 1000] m per unit");
  ImportOptions o;
  o.scale = f.scale();
  o.max_points = max_points;
  if (Status s = UpFromProto(f.up(), f.z_up(), UpAxis::kAuto, "groom.file.up", &o.up); !s.ok())
    return s;
  if (in.has_strands_per_wisp()) o.strands_per_wisp = in.strands_per_wisp();
  if (in.has_nodes_per_skeleton()) o.nodes_per_skeleton = in.nodes_per_skeleton();
  StrandSet strands;
  if (Status s = ReadHairFile(format, f.data(), &strands); !s.ok())
    return InvalidArgument("groom.file.data: " + s.message());
  if (strands.StrandCount() == 0)
    return InvalidArgument("groom.file.data: holds no strand of two or more finite points (" +
                           std::to_string(strands.dropped) + " dropped)");
  FileFrame frame;
  BodyDef head;
  std::shared_ptr<HeadMesh> mesh;
  if (in.has_head_mesh()) {
    const pb::HeadMesh& m = in.head_mesh();
    MeshFormat mesh_format;
    if (Status s = MeshFormatFromProto(m, kMaxGroomFileBytes, &mesh_format); !s.ok()) return s;
    const FileFrame hair = GuessHairFrame(strands, o.scale, o.up);
    FileFrame mesh_frame = hair;
    if (m.scale() > 0.0) mesh_frame.scale = m.scale();
    if (Status s = UpFromProto(m.up(), m.z_up(), hair.up, "groom.head_mesh.up", &mesh_frame.up);
        !s.ok())
      return s;
    mesh = std::make_shared<HeadMesh>();
    if (Status s = PlaceHeadMesh(mesh_format, m.data(), &mesh_frame, mesh.get()); !s.ok())
      return {s.code(), "groom.head_mesh.data: " + s.message()};
    frame = hair;
    frame.turns = mesh_frame.turns;
    frame.offset = mesh_frame.offset;
    head = BodyForHeadMesh(mesh);
    o.frame = &frame;
    o.head = &head;
  }
  auto imported = std::make_shared<ImportedGroom>();
  if (Status s = WispsFromStrands(strands, o, imported.get()); !s.ok())
    return {s.code(), "groom.file: " + s.message()};
  *out = ImportedGroomDef(std::move(imported), seed);
  out->head_mesh = std::move(mesh);
  if (in.has_children_per_wisp()) out->children_per_wisp = in.children_per_wisp();
  return ValidateGroomDef(*out);
}

// The groom without its head.
Status GroomShapeFromProto(const pb::Groom& in, uint64_t seed, GroomDef* out, size_t max_file_bytes,
                           int64_t max_points) {
  if (in.has_file()) return GroomFromFile(in, seed, max_file_bytes, max_points, out);
  if (in.preset().size() > kMaxNameChars)
    return InvalidArgument("groom.preset: unknown groom preset " + Echo(in.preset()));
  Status s = GroomPreset(PresetFromProto(in), seed, out);
  if (!s.ok()) return InvalidArgument("groom." + s.message());
  if (in.has_wisp_count()) out->wisp_count = in.wisp_count();
  if (in.has_strands_per_wisp()) SetStrandsPerWisp(in.strands_per_wisp(), out);
  if (in.has_wisp_radius()) out->wisp_radius = in.wisp_radius();
  if (in.has_nodes_per_skeleton()) out->nodes_per_skeleton = in.nodes_per_skeleton();
  if (in.has_length()) out->length = in.length();
  if (in.has_curl_radius()) out->curl_radius = in.curl_radius();
  if (in.has_curl_period()) out->curl_period = in.curl_period();
  if (in.has_color()) out->color = V(in.color());
  if (in.has_children_per_wisp()) out->children_per_wisp = in.children_per_wisp();
  return ValidateGroomDef(*out);
}

}  // namespace

Status GroomFromProto(const pb::Groom& in, uint64_t seed, GroomDef* out, size_t max_file_bytes,
                      int64_t max_imported_points) {
  if (Status s = GroomShapeFromProto(in, seed, out, max_file_bytes, max_imported_points); !s.ok())
    return s;
  if (in.has_head_mesh() && !in.has_file())
    if (Status s = HeadMeshFromProto(in.head_mesh(), kMaxGroomFileBytes, &out->head_mesh); !s.ok())
      return s;
  return Status::Ok();
}

void GroomToProto(const GroomDef& g, const std::string& preset, pb::Groom* out) {
  out->set_preset(preset);
  out->set_wisp_count(g.wisp_count);
  out->set_strands_per_wisp(g.strands_per_wisp);
  out->set_children_per_wisp(g.children_per_wisp);
  out->set_nodes_per_skeleton(g.nodes_per_skeleton);
  out->set_length(g.length);
  out->set_curl_radius(g.curl_radius);
  out->set_curl_period(g.curl_period);
  out->set_wisp_radius(g.wisp_radius);
  V(g.color, out->mutable_color());
}

pb::HairInteraction HairInteractionToProto(HairInteraction interaction) {
  return interaction == HairInteraction::kVolumetric ? pb::VOLUMETRIC : pb::PAIRWISE;
}

Status MaterialFromProto(const pb::CreateSessionRequest& in, MaterialDef* out) {
  MaterialDef m;
  switch (in.hair_interaction()) {
    case pb::PAIRWISE:
      m.hair_interaction = HairInteraction::kPairwise;
      break;
    // The service's default (docs/MODEL.md 4): as the paper's effects and
    // look, at a fraction of the cost, and no limit on touching pairs.
    case pb::HAIR_INTERACTION_UNSPECIFIED:
    case pb::VOLUMETRIC:
      m.hair_interaction = HairInteraction::kVolumetric;
      break;
    default:
      return InvalidArgument("hair_interaction: unknown value " +
                             std::to_string(in.hair_interaction()) + " (PAIRWISE or VOLUMETRIC)");
  }
  *out = m;
  return Status::Ok();
}

Status EnvironmentFromProto(const pb::Environment& in, Environment* out) {
  *out = DefaultEnvironment();
  return MergeEnvironment(in, out);
}

Status MergeEnvironment(const pb::Environment& in, Environment* env, const DryerAim* aim) {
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
  if (d.has_aim()) {
    if (aim == nullptr)
      return InvalidArgument(
          "environment.dryer.aim: only SetEnvironment aims (at the session's hair)");
    e.dryer.origin = aim->origin;
    e.dryer.direction = aim->direction;
  }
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

namespace {

pb::UpAxis UpToProto(UpAxis up) {
  return static_cast<pb::UpAxis>(up);  // numbered alike (UpFromProto)
}

void ImportReportToProto(const ImportedGroom& g, pb::ImportReport* out) {
  const ImportReport& r = g.report;
  out->set_scale(r.frame.scale);
  out->set_scale_guessed(r.scale_guessed);
  out->set_up(UpToProto(r.frame.up));
  out->set_up_guessed(r.up_guessed);
  out->set_quarter_turns(r.frame.turns);
  V(r.frame.offset, out->mutable_offset());
  out->set_strands_in_file(r.strands_in_file);
  out->set_strands_kept(g.strands);
  out->set_dropped_by_reader(r.dropped_by_reader);
  out->set_dropped_zero_length(r.dropped_zero_length);
  out->set_dropped_outliers(r.dropped_outliers);
  out->set_fibre_radius(r.fibre_radius);
  out->set_fibre_radius_from(r.fibre_radius_from);
  out->set_head_fitted(r.head_fitted);
  out->set_wisps(g.nwisp);
}

}  // namespace

void SessionToProto(const SessionEntry& e, const std::string& pod, pb::Session* out) {
  const SessionSummary sum = e.summary();
  out->set_name(e.Name());
  GroomToProto(e.model.groom, e.preset, out->mutable_groom());
  out->set_seed(e.model.groom.seed);
  out->set_wisps(e.model.nwisp);
  out->set_strands(e.model.nwisp * e.model.nstrand);
  out->set_nodes(e.model.NodeCount());
  out->set_simulated_time(sum.time);
  out->set_steps(sum.steps);
  out->set_bonds(sum.bonds);
  out->set_mean_wetness(sum.mean_wetness);
  out->set_mean_fixative(sum.mean_fixative);
  EnvironmentToProto(sum.env, out->mutable_environment());
  out->set_pod(pod);
  out->set_hair_interaction(HairInteractionToProto(e.model.material.hair_interaction));
  if (const ImportedGroom* g = e.model.groom.imported.get();
      g != nullptr && g->report.strands_in_file > 0)
    ImportReportToProto(*g, out->mutable_imported());
}

uint64_t CreateRequestFingerprint(const pb::CreateSessionRequest& in) {
  pb::CreateSessionRequest r = in;
  r.clear_request_id();
  std::string bytes;
  {
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    r.SerializeToCodedStream(&coded);
  }
  return Fnv1a64(bytes);
}

Status PageSizeFromProto(int page_size, int* out) {
  if (page_size < 0 || page_size > kMaxPageSize)
    return InvalidArgument("page_size: must be in [0, " + std::to_string(kMaxPageSize) + "]");
  *out = page_size == 0 ? kDefaultPageSize : page_size;
  return Status::Ok();
}

// ----- Substances and the head -----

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
    case pb::Region::kBrush:
      return InvalidArgument("region.brush: resolved against a session (ApplySubstance)");
    case pb::Region::kSection: {
      ScalpSection s;
      if (!ParseScalpSection(in.section(), &s))
        return InvalidArgument("region.section: unknown section " + Echo(in.section()) +
                               " (fringe, crown, left, right, back, nape)");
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

void ApplyResultToProto(const ApplyResult& r, int bonds, pb::ApplySubstanceResponse* out) {
  out->set_nodes_touched(r.nodes_touched);
  out->set_bonds_formed(r.bonds_formed);
  out->set_bonds(bonds);
}

Status HeadPoseFromProto(const pb::SetHeadPoseRequest& in, HeadPose* out) {
  const Vec3 p = V(in.position()), axis = V(in.rotation_axis());
  const double angle = in.rotation_angle();
  if (!p.allFinite() || p.norm() > 2.0)
    return InvalidArgument("position: must be finite, within 2 m");
  if (!axis.allFinite()) return InvalidArgument("rotation_axis: must be finite");
  if (!std::isfinite(angle)) return InvalidArgument("rotation_angle: must be finite");
  // Below 1e-9 the axis has no direction: no rotation.
  if (axis.norm() < 1e-9 && angle != 0.0)
    return InvalidArgument("rotation_axis: must be non-zero when rotation_angle is set");
  HeadPose pose;
  pose.position = p;
  if (axis.norm() >= 1e-9) pose.rotation = Quat(Eigen::AngleAxisd(angle, axis.normalized()));
  *out = pose;
  return Status::Ok();
}

// ----- Stepping -----

Status StepOptionsFromProto(double dt, size_t max_hair_pairs, StepOptions* out) {
  StepOptions o;
  o.dt = dt == 0 ? kDefaultDt : dt;
  o.max_hair_pairs = max_hair_pairs;
  if (Status s = ValidateStepOptions(o); !s.ok()) return s;
  *out = o;
  return Status::Ok();
}

Status StepRequestFromProto(const pb::StepSessionRequest& in, const ServiceLimits& limits,
                            StepRequest* out) {
  StepOptions o;
  if (Status s = StepOptionsFromProto(in.dt(), limits.max_hair_pairs, &o); !s.ok()) return s;
  double want = 0;  // steps, in double: a tiny dt can make more than an int holds
  switch (in.duration_case()) {
    case pb::StepSessionRequest::kFrames:
      if (in.frames() < 1 || in.frames() > limits.max_frames_per_call)
        return InvalidArgument("frames: must be in [1, " +
                               std::to_string(limits.max_frames_per_call) + "]");
      want = std::max(1.0, std::round(in.frames() * kFrameSeconds / o.dt));
      break;
    case pb::StepSessionRequest::kSeconds:
      if (!std::isfinite(in.seconds()) || in.seconds() <= 0 ||
          in.seconds() > limits.max_seconds_per_call)
        return InvalidArgument("seconds: must be in (0, " +
                               std::to_string(limits.max_seconds_per_call) + "]");
      want = std::max(1.0, std::ceil(in.seconds() / o.dt - 1e-9));
      break;
    default:
      return InvalidArgument("duration: set frames or seconds");
  }
  if (want > limits.max_steps_per_call) {
    char m[160];
    std::snprintf(m, sizeof m, "dt: %g s makes %.0f steps of this duration, at most %d per call",
                  o.dt, want, limits.max_steps_per_call);
    return InvalidArgument(m);
  }
  out->options = o;
  out->steps = static_cast<int>(want);
  return Status::Ok();
}

Status CheckStepWork(int64_t steps, int nodes, const ServiceLimits& limits) {
  if (steps * nodes <= limits.max_node_steps_per_call) return Status::Ok();
  char m[200];
  std::snprintf(m, sizeof m,
                "duration: %lld steps of %d nodes is more work than one call may ask (%lld "
                "node-steps); step in shorter calls",
                static_cast<long long>(steps), nodes,
                static_cast<long long>(limits.max_node_steps_per_call));
  return InvalidArgument(m);
}

void StepProfileToProto(const StepProfile& total, int bonds, pb::StepProfile* out) {
  for (int k = 0; k < kStageCount; ++k) {
    pb::StageTime* st = out->add_stages();
    st->set_stage(StageName(static_cast<Stage>(k)));
    st->set_ms(total.stage_ms[k]);
  }
  out->set_total_ms(total.total_ms);
  out->set_hair_contacts(total.hair_contacts);
  out->set_body_contacts(total.body_contacts);
  out->set_bonds_broken(total.bonds_broken);
  out->set_bonds(bonds);
}

void StepResultToProto(const HairState& state, int steps_taken, const StepProfile& total,
                       pb::StepSessionResponse* out) {
  out->set_simulated_time(state.time);
  out->set_steps(state.steps);
  out->set_steps_taken(steps_taken);
  StepProfileToProto(total, static_cast<int>(state.bonds.size()), out->mutable_profile());
}

// ----- Node states -----

Status WispRangeFromProto(const pb::GetNodeStatesRequest& in, const HairModel& model, int max_nodes,
                          WispRange* out) {
  if (in.wisp_start() < 0 || in.wisp_start() >= model.nwisp)
    return InvalidArgument("wisp_start: must be in [0, " + std::to_string(model.nwisp) + ")");
  if (in.wisp_count() < 0) return InvalidArgument("wisp_count: must not be negative");
  const int fit = std::max(1, max_nodes / model.nnode);
  if (in.wisp_count() > fit)
    return {StatusCode::kResourceExhausted, "wisp_count: at most " + std::to_string(fit) +
                                                " wisps fit one response; page with wisp_start"};
  out->start = in.wisp_start();
  out->count = std::min(in.wisp_count() == 0 ? fit : in.wisp_count(), model.nwisp - out->start);
  return Status::Ok();
}

void NodeStatesToProto(const HairModel& model, const HairState& state, WispRange range,
                       pb::GetNodeStatesResponse* out) {
  const int n0 = model.Node(range.start, 0), n1 = model.Node(range.start + range.count, 0);
  out->set_wisp_start(range.start);
  out->set_wisp_count(range.count);
  out->set_nodes_per_wisp(model.nnode);
  out->set_simulated_time(state.time);
  for (int n = n0; n < n1; ++n) {
    for (int k = 0; k < 3; ++k) {
      out->add_global_positions(static_cast<float>(state.x[n][k]));
      out->add_local_positions(static_cast<float>(state.local[n][k]));
    }
    out->add_radius(static_cast<float>(state.radius[n]));
    out->add_wetness(static_cast<float>(state.wetness[n]));
    out->add_fixative(static_cast<float>(state.fixative[n]));
  }
  // Bonds with at least one node in the range.
  for (const Bond& b : state.bonds)
    if ((b.a >= n0 && b.a < n1) || (b.b >= n0 && b.b < n1)) {
      pb::Bond* bond = out->add_bonds();
      bond->set_node_a(b.a);
      bond->set_node_b(b.b);
      bond->set_rest_length(b.rest_length);
      bond->set_stiffness(b.stiffness);
    }
  const int next = range.start + range.count;
  out->set_next_wisp_start(next < model.nwisp ? next : -1);
}

// ----- Rendering -----

// The ray through (x, y) of a frame drawn by `camera` at w x h (0: the
// default 640 x 480); `field` names the message in errors.
static Status ImageRayFromProto(const pb::Camera& camera, int width, int height, double x, double y,
                                const std::string& field, Vec3* origin, Vec3* direction) {
  Camera c;
  if (Status s = CameraFromProto(camera, field + ".camera", &c); !s.ok()) return s;
  const int w = width == 0 ? 640 : width, h = height == 0 ? 480 : height;
  if (w < 1 || h < 1 || w > 4096 || h > 4096)
    return InvalidArgument(field + ".width, height: must be in [1, 4096]");
  if (!(x >= 0 && x <= 1 && y >= 0 && y <= 1))
    return InvalidArgument(field + ".x, y: must be in [0, 1]");
  CameraRay(c, static_cast<double>(w) / h, x, y, origin, direction);
  return Status::Ok();
}

Status BrushFromProto(const pb::Region& in, BrushRay* out) {
  const pb::Region::Brush& b = in.brush();
  if (Status s = ImageRayFromProto(b.camera(), b.width(), b.height(), b.x(), b.y(), "region.brush",
                                   &out->origin, &out->direction);
      !s.ok())
    return s;
  if (!(b.radius() > 0 && b.radius() <= 0.2))
    return InvalidArgument("region.brush.radius: must be in (0, 0.2] m");
  if (!(in.falloff() >= 0 && in.falloff() <= 1))
    return InvalidArgument("region.falloff: must be in [0, 1]");
  out->radius = b.radius();
  out->falloff = in.falloff();
  return Status::Ok();
}

Status DryerAimFromProto(const pb::Dryer::Aim& in, AimRay* out) {
  if (Status s = ImageRayFromProto(in.camera(), in.width(), in.height(), in.x(), in.y(),
                                   "environment.dryer.aim", &out->origin, &out->direction);
      !s.ok())
    return s;
  const double standoff = in.standoff() == 0 ? 0.25 : in.standoff();
  if (!(standoff > 0 && standoff <= 1))
    return InvalidArgument("environment.dryer.aim.standoff: must be in (0, 1] m");
  out->standoff = standoff;
  return Status::Ok();
}

void BrushHitToProto(const BrushHit& hit, pb::ApplySubstanceResponse* out) {
  out->mutable_brush()->set_hit(BrushHitName(hit.what));
  if (hit.what != BrushHit::What::kNone) V(hit.point, out->mutable_brush()->mutable_point());
}

Status CameraFromProto(const pb::Camera& c, const std::string& field, Camera* out) {
  const double distance = c.distance() == 0 ? 1.2 : c.distance();
  if (!std::isfinite(distance) || distance < 0.1 || distance > 20)
    return InvalidArgument(field + ".distance: must be in [0.1, 20] m");
  const Vec3 target(0.0, -0.1, 0.0);
  switch (c.kind_case()) {
    case pb::Camera::KIND_NOT_SET:
      *out = NamedCamera(NamedView::kFront, target, distance);
      break;
    case pb::Camera::kView: {
      NamedView v;
      if (!ParseNamedView(c.view(), &v))
        return InvalidArgument(field + ".view: unknown view " + Echo(c.view()) +
                               " (front, back, left, right, three-quarter)");
      *out = NamedCamera(v, target, distance);
      break;
    }
    case pb::Camera::kLookAt: {
      const auto& l = c.look_at();
      out->eye = V(l.eye());
      out->target = V(l.target());
      out->up = l.has_up() ? V(l.up()) : Vec3::UnitY();
      out->fov_y = l.fov_y() == 0 ? 0.6 : l.fov_y();
      for (auto [v, f] : {std::pair{out->eye, "eye"}, {out->target, "target"}, {out->up, "up"}})
        if (Status s = Finite(v, field + ".look_at." + f); !s.ok()) return s;
      break;
    }
  }
  return Status::Ok();
}

Status RenderOptionsFromProto(const pb::RenderOptions& in, RenderRequest* out) {
  RenderScene& sc = out->scene;
  sc.width = in.width() == 0 ? 640 : in.width();
  sc.height = in.height() == 0 ? 480 : in.height();
  if (in.width() < 0) return InvalidArgument("options.width: must be positive");
  if (in.height() < 0) return InvalidArgument("options.height: must be positive");
  if (in.has_shadows()) sc.shadows = in.shadows();
  if (in.has_max_strand_stride()) sc.max_strand_stride = in.max_strand_stride();
  if (Status s = CameraFromProto(in.camera(), "options.camera", &sc.camera); !s.ok()) return s;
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
  out->supersample = in.supersample() == 0 ? 1 : in.supersample();
  if (out->supersample < 1 || out->supersample > 4)
    return InvalidArgument("options.supersample: must be in [1, 4]");
  if (Status s = ValidateScene(sc); !s.ok()) return InvalidArgument("options." + s.message());
  if (sc.width * out->supersample > 4096 || sc.height * out->supersample > 4096)
    return InvalidArgument("options.supersample: width and height times " +
                           std::to_string(out->supersample) + " must be at most 4096");
  sc.width *= out->supersample;
  sc.height *= out->supersample;
  sc.transparent = in.transparent();
  if (sc.transparent && out->encoding == pb::JPEG)
    return InvalidArgument("options.transparent: JPEG has no alpha (use PNG or RAW_RGBA)");
  return Status::Ok();
}

Status ImageToProto(const Image& image, const RenderRequest& request,
                    pb::RenderFrameResponse* out) {
  std::string* bytes = out->mutable_image();
  if (request.encoding == pb::JPEG) {
    if (Status s = EncodeJpeg(image, request.quality, bytes); !s.ok()) return s;
  } else if (request.encoding == pb::PNG) {
    if (Status s = EncodePng(image, request.quality, bytes); !s.ok()) return s;
  } else {
    bytes->assign(reinterpret_cast<const char*>(image.rgba.data()), image.rgba.size());
  }
  out->set_encoding(request.encoding);
  out->set_width(image.width);
  out->set_height(image.height);
  return Status::Ok();
}

void RenderTimingsToProto(double geometry_ms, const RenderTimings& render, double encode_ms,
                          pb::RenderTimings* out) {
  out->set_geometry_ms(geometry_ms);
  out->set_render_ms(render.total_ms);
  out->set_strand_stride(render.strand_stride);
  out->set_encode_ms(encode_ms);
}

// ----- Streaming -----

Status StreamRequestFromProto(const pb::StreamFramesRequest& in, const ServiceLimits& limits,
                              StreamRequest* out) {
  StreamRequest r;
  r.fps = in.fps() == 0 ? 10.0 : in.fps();
  if (!std::isfinite(r.fps) || r.fps < kMinStreamFps || r.fps > 60)
    return InvalidArgument("fps: must be in [0.1, 60] (0: 10)");
  if (in.max_frames() < 0 || in.max_frames() > 100000)
    return InvalidArgument("max_frames: must be in [0, 100000]");
  r.max_frames = in.max_frames();
  if (Status s = StepOptionsFromProto(in.dt(), limits.max_hair_pairs, &r.step); !s.ok()) return s;
  if (1.0 / r.step.dt > limits.max_steps_per_call)
    return InvalidArgument("dt: must be at least 1/" + std::to_string(limits.max_steps_per_call) +
                           " s in a stream (one second of catching up is 1 / dt steps)");
  r.catch_up = static_cast<int>(1.0 / r.step.dt) + 1;
  RenderRequest check;
  if (Status s = RenderOptionsFromProto(in.options(), &check); !s.ok()) return s;
  *out = r;
  return Status::Ok();
}

void StreamFrameToProto(int frame, int steps, pb::StreamFramesResponse* out) {
  out->set_frame(frame);
  out->set_steps_skipped(std::max(0, steps - 1));
  out->set_simulated_time(out->image().simulated_time());
}

Status HairFileFormatFromProto(pb::HairFileFormat in, const std::string& field,
                               HairFileFormat* out) {
  switch (in) {
    case pb::HAIR_FILE_FORMAT_HAIR:
      *out = HairFileFormat::kCyHair;
      return Status::Ok();
    case pb::HAIR_FILE_FORMAT_DATA:
      *out = HairFileFormat::kUscData;
      return Status::Ok();
    case pb::HAIR_FILE_FORMAT_PLY:
      *out = HairFileFormat::kPly;
      return Status::Ok();
    default:
      return InvalidArgument(field + ": " +
                             std::string(in == pb::HAIR_FILE_FORMAT_UNSPECIFIED
                                             ? "required"
                                             : "unknown value " + std::to_string(in)) +
                             " (HAIR_FILE_FORMAT_HAIR, _DATA or _PLY)");
  }
}

Status ExportRequestFromProto(const pb::ExportStrandsRequest& in, ExportRequest* out) {
  ExportRequest r;
  if (Status s = HairFileFormatFromProto(in.format(), "format", &r.format); !s.ok()) return s;
  switch (in.source()) {
    case pb::STRAND_SOURCE_UNSPECIFIED:
    case pb::STRAND_SOURCE_RENDERED:
      r.source = StrandSource::kRendered;
      break;
    case pb::STRAND_SOURCE_SKELETONS:
      r.source = StrandSource::kSkeletons;
      break;
    default:
      return InvalidArgument("source: unknown value " + std::to_string(in.source()) +
                             " (STRAND_SOURCE_RENDERED or STRAND_SOURCE_SKELETONS)");
  }
  r.subdivisions = in.subdivisions() == 0 ? 4 : in.subdivisions();
  if (r.subdivisions < 1 || r.subdivisions > 8)
    return InvalidArgument("subdivisions: must be in [1, 8]");
  *out = r;
  return Status::Ok();
}

}  // namespace hairsim

// ----- Batch jobs -----

namespace hairsim {

namespace {

// `s` with `prefix` before its message (which starts with the field).
Status Within(const std::string& prefix, const Status& s) {
  return s.ok() ? s : Status{s.code(), prefix + s.message()};
}

Status JobEventFromProto(const pb::JobEvent& ev, int frames, const std::string& field,
                         const Environment& env) {
  if (ev.frame() < 0 || ev.frame() >= frames)
    return InvalidArgument(field + ".frame: must be in [0, frames)");
  switch (ev.action_case()) {
    case pb::JobEvent::kApply: {
      const pb::ApplySubstanceRequest& a = ev.apply();
      const std::string f = field + ".apply.";
      if (a.substance() != pb::WATER && a.substance() != pb::FIXATIVE)
        return InvalidArgument(f + "substance: must be WATER or FIXATIVE");
      if (Status s = ValidateAmount(a.amount(), f + "amount"); !s.ok()) return s;
      if (Status s = ValidateAmount(a.strength(), f + "strength"); !s.ok()) return s;
      Region region;
      BrushRay ray;
      return Within(f, a.region().has_brush() ? BrushFromProto(a.region(), &ray)
                                              : RegionFromProto(a.region(), &region));
    }
    case pb::JobEvent::kEnvironment: {
      const std::string f = field + ".";
      const pb::Environment& in = ev.environment();
      AimRay ray;
      if (in.dryer().has_aim())
        if (Status s = DryerAimFromProto(in.dryer().aim(), &ray); !s.ok()) return Within(f, s);
      // Where the aim will land is known only when the event is done.
      const DryerAim somewhere{Vec3(0.0, 0.0, 0.5), -Vec3::UnitZ()};
      Environment e = env;
      return Within(f, MergeEnvironment(in, &e, &somewhere));
    }
    case pb::JobEvent::ACTION_NOT_SET:
      break;
  }
  return InvalidArgument(field + ": needs apply or environment");
}

// Keys at frames in [0, frames), increasing; `convert` checks one.
template <typename Key, typename Convert>
Status KeysFromProto(const google::protobuf::RepeatedPtrField<Key>& in, int frames,
                     const std::string& field, Convert convert) {
  for (int i = 0; i < in.size(); ++i) {
    const std::string f = field + "[" + std::to_string(i) + "]";
    if (in[i].frame() < 0 || in[i].frame() >= frames)
      return InvalidArgument(f + ".frame: must be in [0, frames)");
    if (i > 0 && in[i].frame() <= in[i - 1].frame())
      return InvalidArgument(f + ".frame: keys must be in increasing frames");
    if (Status s = convert(in[i], f); !s.ok()) return s;
  }
  return Status::Ok();
}

}  // namespace

Status JobPlanFromProto(const pb::JobSpec& in, const ServiceLimits& limits, JobPlan* out,
                        bool to_run) {
  JobPlan p;
  const pb::CreateSessionRequest& session = in.session();
  if (to_run) {
    if (Status s = GroomFromProto(session.groom(), session.seed(), &p.groom, kMaxGroomFileBytes,
                                  limits.max_imported_points);
        !s.ok())
      return Within("spec.session.", s);
    p.preset = PresetFromProto(session.groom());
    if (Status s = MaterialFromProto(session, &p.material); !s.ok())
      return Within("spec.session.", s);
    if (Status s = EnvironmentFromProto(session.environment(), &p.env); !s.ok())
      return Within("spec.session.", s);
  }
  p.frames = in.frames();
  if (p.frames < 1 || p.frames > kMaxJobFrames)
    return InvalidArgument("spec.frames: must be in [1, " + std::to_string(kMaxJobFrames) + "]");
  p.fps = in.fps() == 0 ? 30.0 : in.fps();
  if (!(p.fps > 0 && p.fps <= 240)) return InvalidArgument("spec.fps: must be in (0, 240]");
  p.steps_per_frame = in.steps_per_frame() == 0 ? 1 : in.steps_per_frame();
  if (p.steps_per_frame < 1 || p.steps_per_frame > kMaxStepsPerFrame)
    return InvalidArgument("spec.steps_per_frame: must be in [1, " +
                           std::to_string(kMaxStepsPerFrame) + "]");
  const double dt = 1.0 / (p.fps * p.steps_per_frame);
  if (Status s = StepOptionsFromProto(dt, limits.max_hair_pairs, &p.step); !s.ok())
    return InvalidArgument("spec.fps, steps_per_frame: a step of " + std::to_string(dt) + " s; " +
                           s.message());
  // A batch frame draws every strand unless it says otherwise.
  pb::RenderOptions render = in.render();
  if (!render.has_max_strand_stride()) render.set_max_strand_stride(1);
  if (Status s = RenderOptionsFromProto(render, &p.render); !s.ok()) {
    const std::string& m = s.message();  // "options.FIELD: ..."
    return {s.code(), "spec.render." + (m.rfind("options.", 0) == 0 ? m.substr(8) : m)};
  }
  if (p.render.encoding == pb::RAW_RGBA)
    return InvalidArgument("spec.render.encoding: a job keeps PNG or JPEG frames");
  if (Status s = KeysFromProto(in.camera_path(), p.frames, "spec.camera_path",
                               [&](const pb::CameraKey& k, const std::string& f) {
                                 CameraKeyframe key{k.frame(), p.render.scene.camera};
                                 Status st =
                                     CameraFromProto(k.camera(), f + ".camera", &key.camera);
                                 p.camera_path.push_back(key);
                                 return st;
                               });
      !s.ok())
    return s;
  if (Status s = KeysFromProto(in.head_path(), p.frames, "spec.head_path",
                               [&](const pb::HeadKey& k, const std::string& f) {
                                 pb::SetHeadPoseRequest pose;
                                 *pose.mutable_position() = k.position();
                                 *pose.mutable_rotation_axis() = k.rotation_axis();
                                 pose.set_rotation_angle(k.rotation_angle());
                                 HeadKeyframe key{k.frame(), HeadPose{}};
                                 Status st = Within(f + ".", HeadPoseFromProto(pose, &key.pose));
                                 p.head_path.push_back(key);
                                 return st;
                               });
      !s.ok())
    return s;
  if (!to_run) {
    *out = std::move(p);
    return Status::Ok();
  }
  if (in.events_size() > kMaxJobEvents)
    return InvalidArgument("spec.events: at most " + std::to_string(kMaxJobEvents));
  for (int i = 0; i < in.events_size(); ++i) {
    const std::string f = "spec.events[" + std::to_string(i) + "]";
    if (Status s = JobEventFromProto(in.events(i), p.frames, f, p.env); !s.ok()) return s;
    p.event_order.push_back(i);
  }
  std::stable_sort(p.event_order.begin(), p.event_order.end(),
                   [&](int a, int b) { return in.events(a).frame() < in.events(b).frame(); });
  *out = std::move(p);
  return Status::Ok();
}

void JobToProtoLocked(const JobEntry& j, pb::Job* out) {
  out->set_name(j.Name());
  *out->mutable_spec() = j.spec;
  out->set_state(j.state);
  out->set_done(j.done());
  out->set_frames_done(j.frames_done);
  out->set_progress(static_cast<double>(j.frames_done) / j.plan.frames);
  out->set_error_code(j.error_code);
  out->set_error_message(j.error_message);
  out->set_frame_bytes(j.frame_bytes);
  out->set_create_time(j.create_time);
  out->set_end_time(j.end_time);
}

void JobToProto(const JobEntry& j, pb::Job* out) {
  std::lock_guard<std::mutex> lock(j.mu);
  JobToProtoLocked(j, out);
}

}  // namespace hairsim
