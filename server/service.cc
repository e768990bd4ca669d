#include "service.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "convert.h"
#include "hairsim/renderer/encode.h"
#include "hairsim/renderer/scene_builder.h"
#include "hairsim/sim/geometry.h"
#include "hairsim/sim/snapshot.h"
#include "hairsim/sim/substances.h"

namespace hairsim {

using Clock = std::chrono::steady_clock;

using v1::StreamFramesResponse;

static double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}
static grpc::Status Invalid(const std::string& m) {
  return {grpc::StatusCode::INVALID_ARGUMENT, m};
}

HairSimulationService::HairSimulationService(SessionManager* sessions, RenderPool* renderer,
                                             ServiceLimits limits)
    : sessions_(sessions), renderer_(renderer), limits_(limits) {}

grpc::Status HairSimulationService::CreateSession(Ctx*, const v1::CreateSessionRequest* req,
                                                  v1::CreateSessionResponse* resp) {
  GroomDef groom;
  if (auto s = GroomFromProto(req->groom(), req->seed(), &groom); !s.ok()) return ToGrpc(s);
  Environment env = DefaultEnvironment();
  if (req->has_environment())
    if (auto s = MergeEnvironment(req->environment(), &env); !s.ok()) return ToGrpc(s);
  std::shared_ptr<SessionEntry> e;
  const std::string preset = req->groom().preset().empty() ? "figure5" : req->groom().preset();
  if (auto s = sessions_->Create(groom, preset, env, req->session_id(), req->request_id(), &e);
      !s.ok())
    return ToGrpc(s);
  std::lock_guard<std::mutex> lock(e->mu);
  SessionToProto(*e, sessions_->pod(), resp->mutable_session());
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::GetSession(Ctx*, const v1::GetSessionRequest* req,
                                               v1::GetSessionResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = sessions_->Get(req->name(), &e); !s.ok()) return ToGrpc(s);
  std::lock_guard<std::mutex> lock(e->mu);
  SessionToProto(*e, sessions_->pod(), resp->mutable_session());
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::ListSessions(Ctx*, const v1::ListSessionsRequest* req,
                                                 v1::ListSessionsResponse* resp) {
  if (req->page_size() < 0 || req->page_size() > 1000)
    return Invalid("page_size: must be in [0, 1000]");
  const int size = req->page_size() == 0 ? 50 : req->page_size();
  bool more = false;
  const auto list = sessions_->List(req->page_token(), size, &more);
  for (const auto& e : list) {
    std::lock_guard<std::mutex> lock(e->mu);
    SessionToProto(*e, sessions_->pod(), resp->add_sessions());
  }
  if (more && !list.empty()) resp->set_next_page_token(list.back()->id);
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::DeleteSession(Ctx*, const v1::DeleteSessionRequest* req,
                                                  v1::DeleteSessionResponse*) {
  return ToGrpc(sessions_->Delete(req->name()));
}

grpc::Status HairSimulationService::ApplySubstance(Ctx*, const v1::ApplySubstanceRequest* req,
                                                   v1::ApplySubstanceResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = sessions_->Get(req->name(), &e); !s.ok()) return ToGrpc(s);
  Region region;
  if (auto s = RegionFromProto(req->region(), &region); !s.ok()) return ToGrpc(s);
  std::lock_guard<std::mutex> lock(e->mu);
  ApplyResult r;
  hairsim::Status s;
  switch (req->substance()) {
    case v1::WATER:
      s = ApplyWater(e->model, region, req->amount(), &e->state, &r);
      break;
    case v1::FIXATIVE:
      s = ApplyFixative(e->model, region, req->amount(), req->strength(), &e->state,
                        e->workspace.get(), &r, limits_.max_hair_pairs);
      break;
    default:
      return Invalid("substance: must be WATER or FIXATIVE");
  }
  if (!s.ok()) return ToGrpc(s);
  resp->set_nodes_touched(r.nodes_touched);
  resp->set_bonds_formed(r.bonds_formed);
  resp->set_bonds(static_cast<int>(e->state.bonds.size()));
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::SetEnvironment(Ctx*, const v1::SetEnvironmentRequest* req,
                                                   v1::SetEnvironmentResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = sessions_->Get(req->name(), &e); !s.ok()) return ToGrpc(s);
  std::lock_guard<std::mutex> lock(e->mu);
  if (auto s = MergeEnvironment(req->environment(), &e->state.env); !s.ok()) return ToGrpc(s);
  EnvironmentToProto(e->state.env, resp->mutable_environment());
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::SetHeadPose(Ctx*, const v1::SetHeadPoseRequest* req,
                                                v1::SetHeadPoseResponse*) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = sessions_->Get(req->name(), &e); !s.ok()) return ToGrpc(s);
  const Vec3 p(req->position().x(), req->position().y(), req->position().z());
  const Vec3 axis(req->rotation_axis().x(), req->rotation_axis().y(), req->rotation_axis().z());
  if (!p.allFinite() || p.norm() > 2.0) return Invalid("position: must be finite, within 2 m");
  if (!axis.allFinite()) return Invalid("rotation_axis: must be finite");
  if (!std::isfinite(req->rotation_angle())) return Invalid("rotation_angle: must be finite");
  if (axis.norm() < 1e-9 && req->rotation_angle() != 0.0)
    return Invalid("rotation_axis: must be non-zero when rotation_angle is set");
  HeadPose pose;
  pose.position = p;
  if (axis.norm() >= 1e-9)
    pose.rotation = Quat(Eigen::AngleAxisd(req->rotation_angle(), axis.normalized()));
  std::lock_guard<std::mutex> lock(e->mu);
  e->state.head_target = pose;
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::StepSession(Ctx* ctx, const v1::StepSessionRequest* req,
                                                v1::StepSessionResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = sessions_->Get(req->name(), &e); !s.ok()) return ToGrpc(s);
  StepOptions o;
  o.dt = req->dt() == 0 ? 1.0 / 30.0 : req->dt();
  o.max_hair_pairs = limits_.max_hair_pairs;
  if (auto s = ValidateStepOptions(o); !s.ok()) return ToGrpc(s);
  double want = 0;  // steps, in double: a tiny dt can make more than an int holds
  switch (req->duration_case()) {
    case v1::StepSessionRequest::kFrames:
      if (req->frames() < 1 || req->frames() > limits_.max_frames_per_call)
        return Invalid("frames: must be in [1, " + std::to_string(limits_.max_frames_per_call) +
                       "]");
      want = std::max(1.0, std::round(req->frames() * (1.0 / 30.0) / o.dt));
      break;
    case v1::StepSessionRequest::kSeconds:
      if (!std::isfinite(req->seconds()) || req->seconds() <= 0 ||
          req->seconds() > limits_.max_seconds_per_call)
        return Invalid("seconds: must be in (0, " + std::to_string(limits_.max_seconds_per_call) +
                       "]");
      want = std::max(1.0, std::ceil(req->seconds() / o.dt - 1e-9));
      break;
    default:
      return Invalid("duration: set frames or seconds");
  }
  if (want > limits_.max_steps_per_call) {
    char m[160];
    std::snprintf(m, sizeof m, "dt: %g s makes %.0f steps of this duration, at most %d per call",
                  o.dt, want, limits_.max_steps_per_call);
    return Invalid(m);
  }
  const int steps = static_cast<int>(want);
  std::lock_guard<std::mutex> lock(e->mu);
  StepProfile total;
  int taken = 0;
  for (; taken < steps; ++taken) {
    // Between steps: stop on cancellation or a passed deadline, keeping the
    // steps already taken.
    if (ctx->IsCancelled())
      return {grpc::StatusCode::CANCELLED, "cancelled after " + std::to_string(taken) + " steps"};
    if (std::chrono::system_clock::now() > ctx->deadline())
      return {grpc::StatusCode::DEADLINE_EXCEEDED, "deadline passed after " +
                                                       std::to_string(taken) + " of " +
                                                       std::to_string(steps) + " steps"};
    StepProfile p;
    if (auto s = Step(e->model, o, e->workspace.get(), &e->state, &p); !s.ok()) return ToGrpc(s);
    total.Accumulate(p);
    total.hair_contacts = p.hair_contacts;
    total.body_contacts = p.body_contacts;
  }
  resp->set_simulated_time(e->state.time);
  resp->set_steps(e->state.steps);
  resp->set_steps_taken(taken);
  v1::StepProfile* prof = resp->mutable_profile();
  for (int k = 0; k < kStageCount; ++k) {
    auto* st = prof->add_stages();
    st->set_stage(StageName(static_cast<Stage>(k)));
    st->set_ms(total.stage_ms[k]);
  }
  prof->set_total_ms(total.total_ms);
  prof->set_hair_contacts(total.hair_contacts);
  prof->set_body_contacts(total.body_contacts);
  prof->set_bonds_broken(total.bonds_broken);
  prof->set_bonds(static_cast<int>(e->state.bonds.size()));
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::Render(SessionEntry* e, const v1::RenderOptions& options,
                                           v1::RenderFrameResponse* out) {
  if (renderer_ == nullptr)
    return {grpc::StatusCode::UNAVAILABLE,
            "render: this server has no OpenGL context (see its log)"};
  RenderRequest rr;
  if (auto s = RenderOptionsFromProto(options, &rr); !s.ok()) return ToGrpc(s);
  const auto t0 = Clock::now();
  std::lock_guard<std::mutex> render_lock(e->render_mu);
  StrandGeometry& geometry = e->render_strands;
  {
    std::lock_guard<std::mutex> lock(e->mu);
    BuildStrandGeometry(e->model, e->state, 4, e->workspace->pool(), &geometry);
    rr.scene.body = MakeBodyMesh(e->model.body, e->state.head_pose);
    out->set_simulated_time(e->state.time);
  }
  rr.scene.strands = &geometry;
  const double geometry_ms = MsSince(t0);
  Image& image = e->render_image;
  RenderTimings rt;
  if (auto s = renderer_->Render(rr.scene, &image, &rt); !s.ok()) return ToGrpc(s);
  const auto t1 = Clock::now();
  std::string* bytes = out->mutable_image();
  if (rr.encoding == v1::JPEG) {
    if (auto s = EncodeJpeg(image, rr.quality, bytes); !s.ok()) return ToGrpc(s);
  } else if (rr.encoding == v1::PNG) {
    if (auto s = EncodePng(image, rr.quality, bytes); !s.ok()) return ToGrpc(s);
  } else {
    bytes->assign(reinterpret_cast<const char*>(image.rgba.data()), image.rgba.size());
  }
  out->set_encoding(rr.encoding);
  out->set_width(image.width);
  out->set_height(image.height);
  out->mutable_timings()->set_geometry_ms(geometry_ms);
  out->mutable_timings()->set_render_ms(rt.total_ms);
  out->mutable_timings()->set_strand_stride(rt.strand_stride);
  out->mutable_timings()->set_encode_ms(MsSince(t1));
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::RenderFrame(Ctx*, const v1::RenderFrameRequest* req,
                                                v1::RenderFrameResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = sessions_->Get(req->name(), &e); !s.ok()) return ToGrpc(s);
  return Render(e.get(), req->options(), resp);
}

grpc::Status HairSimulationService::GetNodeStates(Ctx*, const v1::GetNodeStatesRequest* req,
                                                  v1::GetNodeStatesResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = sessions_->Get(req->name(), &e); !s.ok()) return ToGrpc(s);
  std::lock_guard<std::mutex> lock(e->mu);
  const HairModel& m = e->model;
  const HairState& st = e->state;
  if (req->wisp_start() < 0 || req->wisp_start() >= m.nwisp)
    return Invalid("wisp_start: must be in [0, " + std::to_string(m.nwisp) + ")");
  if (req->wisp_count() < 0) return Invalid("wisp_count: must not be negative");
  const int fit = std::max(1, limits_.max_nodes_per_response / m.nnode);
  if (req->wisp_count() > fit)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            "wisp_count: at most " + std::to_string(fit) +
                " wisps fit one response; page with wisp_start"};
  const int count =
      std::min(req->wisp_count() == 0 ? fit : req->wisp_count(), m.nwisp - req->wisp_start());
  const int n0 = m.Node(req->wisp_start(), 0), n1 = m.Node(req->wisp_start() + count, 0);
  resp->set_wisp_start(req->wisp_start());
  resp->set_wisp_count(count);
  resp->set_nodes_per_wisp(m.nnode);
  resp->set_simulated_time(st.time);
  for (int n = n0; n < n1; ++n) {
    for (int k = 0; k < 3; ++k) {
      resp->add_global_positions(static_cast<float>(st.x[n][k]));
      resp->add_local_positions(static_cast<float>(st.local[n][k]));
    }
    resp->add_radius(static_cast<float>(st.radius[n]));
    resp->add_wetness(static_cast<float>(st.wetness[n]));
    resp->add_fixative(static_cast<float>(st.fixative[n]));
  }
  for (const Bond& b : st.bonds)
    if ((b.a >= n0 && b.a < n1) || (b.b >= n0 && b.b < n1)) {
      auto* pb = resp->add_bonds();
      pb->set_node_a(b.a);
      pb->set_node_b(b.b);
      pb->set_rest_length(b.rest_length);
      pb->set_stiffness(b.stiffness);
    }
  resp->set_next_wisp_start(req->wisp_start() + count < m.nwisp ? req->wisp_start() + count : -1);
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::StreamFrames(Ctx* ctx, const v1::StreamFramesRequest* req,
                                                 grpc::ServerWriter<StreamFramesResponse>* writer) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = sessions_->Get(req->name(), &e); !s.ok()) return ToGrpc(s);
  const double fps = req->fps() == 0 ? 10.0 : req->fps();
  if (!std::isfinite(fps) || fps <= 0 || fps > 60) return Invalid("fps: must be in (0, 60]");
  if (req->max_frames() < 0 || req->max_frames() > 100000)
    return Invalid("max_frames: must be in [0, 100000]");
  StepOptions o;
  o.dt = req->dt() == 0 ? 1.0 / 30.0 : req->dt();
  o.max_hair_pairs = limits_.max_hair_pairs;
  if (auto s = ValidateStepOptions(o); !s.ok()) return ToGrpc(s);
  // A frame catches up at most one second: 1 / dt steps.
  if (1.0 / o.dt > limits_.max_steps_per_call)
    return Invalid("dt: must be at least 1/" + std::to_string(limits_.max_steps_per_call) +
                   " s in a stream (one second of catching up is 1 / dt steps)");
  const int catch_up = static_cast<int>(1.0 / o.dt) + 1;
  RenderRequest check;
  if (auto s = RenderOptionsFromProto(req->options(), &check); !s.ok()) return ToGrpc(s);
  // Real time: the simulation advances with the wall clock, and each frame
  // renders the latest state. A slow reader blocks Write, the clock runs on,
  // and the next frame simply shows a later state (no queue builds up).
  const auto start = Clock::now();
  double simulated = 0.0;
  for (int frame = 0; req->max_frames() == 0 || frame < req->max_frames(); ++frame) {
    if (ctx->IsCancelled()) return {grpc::StatusCode::CANCELLED, "stream cancelled"};
    const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(frame / fps));
    std::this_thread::sleep_until(due);
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    int steps = 0;
    {
      std::lock_guard<std::mutex> lock(e->mu);
      // At most one second of catching up per frame, so a stalled reader
      // cannot make one frame simulate for minutes.
      while (simulated + o.dt <= wall + 1e-9 && steps < catch_up) {
        if (ctx->IsCancelled()) return {grpc::StatusCode::CANCELLED, "stream cancelled"};
        if (auto s = Step(e->model, o, e->workspace.get(), &e->state, nullptr); !s.ok())
          return ToGrpc(s);
        simulated += o.dt;
        ++steps;
      }
      if (simulated + o.dt <= wall) simulated = wall;  // drop what could not be caught up
    }
    StreamFramesResponse out;
    out.set_frame(frame);
    out.set_steps_skipped(std::max(0, steps - 1));
    if (auto s = Render(e.get(), req->options(), out.mutable_image()); !s.ok()) return s;
    out.set_simulated_time(out.image().simulated_time());
    if (!writer->Write(out)) return {grpc::StatusCode::CANCELLED, "stream reader went away"};
  }
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::ExportSnapshot(Ctx*, const v1::ExportSnapshotRequest* req,
                                                   v1::ExportSnapshotResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = sessions_->Get(req->name(), &e); !s.ok()) return ToGrpc(s);
  std::lock_guard<std::mutex> lock(e->mu);
  resp->set_snapshot(SerializeSnapshot(e->model, e->state));
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::ImportSnapshot(Ctx*, const v1::ImportSnapshotRequest* req,
                                                   v1::ImportSnapshotResponse* resp) {
  if (req->snapshot().size() > limits_.max_snapshot_bytes)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED, "snapshot: larger than the server accepts"};
  HairModel m;
  HairState st;
  if (auto s = DeserializeSnapshot(req->snapshot(), &m, &st); !s.ok()) return ToGrpc(s);
  std::shared_ptr<SessionEntry> e;
  if (auto s = sessions_->Import(std::move(m), std::move(st), req->session_id(), &e); !s.ok())
    return ToGrpc(s);
  std::lock_guard<std::mutex> lock(e->mu);
  SessionToProto(*e, sessions_->pod(), resp->mutable_session());
  return grpc::Status::OK;
}

}  // namespace hairsim
