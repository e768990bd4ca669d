#include "service.h"

#include <chrono>
#include <iostream>
#include <thread>

#include "convert.h"
#include "hairsim/renderer/downsample.h"
#include "hairsim/renderer/scene_builder.h"
#include "hairsim/sim/geometry.h"
#include "hairsim/sim/snapshot.h"
#include "hairsim/sim/substances.h"
#include "import_slot.h"

namespace hairsim {

using Clock = std::chrono::steady_clock;

using v1::StreamFramesResponse;

// Curve samples per local segment of the rendered strands.
constexpr int kStrandSubdivisions = 4;

static double MsSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}
static grpc::Status Invalid(const std::string& m) {
  return {grpc::StatusCode::INVALID_ARGUMENT, m};
}

HairSimulationService::HairSimulationService(SessionManager* sessions, RenderPool* renderer,
                                             ServiceLimits limits, const TenantRegistry* tenants,
                                             SessionStore* store, Metrics* metrics, JobTable* jobs)
    : sessions_(sessions),
      renderer_(renderer),
      limits_(limits),
      tenants_(tenants),
      store_(store),
      metrics_(metrics),
      render_cache_(sessions),
      jobs_(jobs) {
  if (jobs_ != nullptr)
    for (int i = 0; i < std::max(1, limits_.job_workers); ++i)
      job_workers_.emplace_back([this] { JobWorker(); });
}

HairSimulationService::~HairSimulationService() {
  if (jobs_ != nullptr) jobs_->Shutdown();  // a running job stops at its next step
  for (std::thread& t : job_workers_) t.join();
}

grpc::Status HairSimulationService::Authenticate(Ctx* ctx, Caller* caller) const {
  *caller = Caller{};
  if (!ready_)
    return {grpc::StatusCode::UNAVAILABLE,
            "server: restoring its sessions and jobs after a start; retry shortly"};
  if (tenants_ == nullptr) return grpc::Status::OK;  // a server without tenants
  const auto& md = ctx->client_metadata();
  const auto it = md.find("authorization");
  Tenant t;
  if (it != md.end() && tenants_->AuthenticateHeader({it->second.data(), it->second.size()}, &t)) {
    *caller = Caller{t.name, t.quota};
    return grpc::Status::OK;
  }
  return {grpc::StatusCode::UNAUTHENTICATED, TenantRegistry::kNeedsToken};
}

grpc::Status HairSimulationService::Find(Ctx* ctx, const std::string& name,
                                         std::shared_ptr<SessionEntry>* e) const {
  Caller caller;
  if (auto s = Authenticate(ctx, &caller); !s.ok()) return s;
  return ToGrpc(sessions_->Get(name, e, caller.tenant));
}

grpc::Status HairSimulationService::CreateSession(Ctx* ctx, const v1::CreateSessionRequest* req,
                                                  v1::CreateSessionResponse* resp) {
  if (!req->groom().has_file()) return Create(ctx, *req, kMaxGroomFileBytes, resp);
  // A file is imported in one of the few slots, as an upload is.
  Caller caller;
  if (auto s = Authenticate(ctx, &caller); !s.ok()) return s;
  const ImportSlot slot(&imports_, limits_.max_concurrent_imports);
  if (auto s = slot.Refusal("groom.file", limits_.max_concurrent_imports); !s.ok()) return s;
  return Create(ctx, *req, kMaxGroomFileBytes, resp);
}

grpc::Status HairSimulationService::Create(Ctx* ctx, const v1::CreateSessionRequest& req,
                                           size_t max_file_bytes, v1::CreateSessionResponse* resp) {
  Caller caller;
  if (auto s = Authenticate(ctx, &caller); !s.ok()) return s;
  GroomDef groom;
  if (auto s = GroomFromProto(req.groom(), req.seed(), &groom, max_file_bytes,
                              limits_.max_imported_points);
      !s.ok())
    return ToGrpc(s);
  MaterialDef material;
  if (auto s = MaterialFromProto(req, &material); !s.ok()) return ToGrpc(s);
  Environment env;
  if (auto s = EnvironmentFromProto(req.environment(), &env); !s.ok()) return ToGrpc(s);
  std::shared_ptr<SessionEntry> e;
  // Idempotency keys are the caller's: one tenant's key is not another's.
  const SessionManager::RequestKey key{caller.tenant, req.request_id(),
                                       CreateRequestFingerprint(req)};
  if (auto s = sessions_->Create(groom, PresetFromProto(req.groom()), env, req.session_id(), key,
                                 &e, caller, material);
      !s.ok())
    return ToGrpc(s);
  {
    // Durable once created: a session the disk cannot hold is not made.
    std::lock_guard<std::mutex> lock(e->mu);
    if (auto kept = KeepNew(e.get(), caller.tenant); !kept.ok()) return kept;
  }
  SessionToProto(*e, sessions_->pod(), resp->mutable_session());
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::UploadGroom(Ctx* ctx,
                                                grpc::ServerReader<v1::UploadGroomRequest>* reader,
                                                v1::CreateSessionResponse* resp) {
  Caller caller;  // refused before it sends the file
  if (auto s = Authenticate(ctx, &caller); !s.ok()) return s;
  const LongCalls::LongCall place(&long_calls_, caller.tenant, "upload");
  if (!place.status().ok()) return place.status();
  IdleWatch::Watched watched(&upload_watch_, ctx);
  const auto dropped = [&] {
    return grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                        "chunk: none came for " + std::to_string(limits_.upload_idle_s) +
                            " s; the upload was dropped (send it again)");
  };
  v1::UploadGroomRequest first;
  if (!reader->Read(&first)) {
    if (watched.timed_out()) return dropped();
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "session: the first message must carry the request, with its groom.file"};
  }
  watched.Touch();
  if (!first.has_session() || !first.session().groom().has_file())
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "session: the first message must carry the request, with its groom.file"};
  // A few uploads at a time: each holds its file in memory.
  const ImportSlot slot(&imports_, limits_.max_concurrent_imports);
  if (auto s = slot.Refusal("groom.file", limits_.max_concurrent_imports); !s.ok()) return s;
  v1::CreateSessionRequest req = std::move(*first.mutable_session());
  std::string* data = req.mutable_groom()->mutable_file()->mutable_data();
  data->append(first.chunk());
  for (v1::UploadGroomRequest next; reader->Read(&next);) {
    watched.Touch();
    if (next.has_session())
      return {grpc::StatusCode::INVALID_ARGUMENT, "session: only in the first message"};
    if (data->size() + next.chunk().size() > kMaxUploadBytes)
      return {grpc::StatusCode::RESOURCE_EXHAUSTED, "chunk: the file passes the " +
                                                        std::to_string(kMaxUploadBytes >> 20) +
                                                        " MiB an upload may carry"};
    data->append(next.chunk());
  }
  if (watched.timed_out()) return dropped();
  return Create(ctx, req, kMaxUploadBytes, resp);
}

grpc::Status HairSimulationService::GetSession(Ctx* ctx, const v1::GetSessionRequest* req,
                                               v1::GetSessionResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = Find(ctx, req->name(), &e); !s.ok()) return s;
  SessionToProto(*e, sessions_->pod(), resp->mutable_session());
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::ListSessions(Ctx* ctx, const v1::ListSessionsRequest* req,
                                                 v1::ListSessionsResponse* resp) {
  Caller caller;
  if (auto s = Authenticate(ctx, &caller); !s.ok()) return s;
  int size = 0;
  if (auto s = PageSizeFromProto(req->page_size(), &size); !s.ok()) return ToGrpc(s);
  bool more = false;
  const auto list = sessions_->List(req->page_token(), size, &more, caller.tenant);
  for (const auto& e : list) SessionToProto(*e, sessions_->pod(), resp->add_sessions());
  if (more && !list.empty()) resp->set_next_page_token(list.back()->id);
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::DeleteSession(Ctx* ctx, const v1::DeleteSessionRequest* req,
                                                  v1::DeleteSessionResponse*) {
  Caller caller;
  if (auto s = Authenticate(ctx, &caller); !s.ok()) return s;
  return ToGrpc(sessions_->Delete(req->name(), caller.tenant));
}

grpc::Status HairSimulationService::ApplySubstance(Ctx* ctx, const v1::ApplySubstanceRequest* req,
                                                   v1::ApplySubstanceResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = Find(ctx, req->name(), &e); !s.ok()) return s;
  return ApplyTo(e.get(), *req, resp);
}

grpc::Status HairSimulationService::ApplyTo(SessionEntry* e, const v1::ApplySubstanceRequest& req,
                                            v1::ApplySubstanceResponse* resp) {
  const bool brush = req.region().has_brush();
  Region region;
  BrushRay ray;
  if (auto s = brush ? BrushFromProto(req.region(), &ray) : RegionFromProto(req.region(), &region);
      !s.ok())
    return ToGrpc(s);
  if (req.substance() != v1::WATER && req.substance() != v1::FIXATIVE)
    return Invalid("substance: must be WATER or FIXATIVE");
  std::lock_guard<std::mutex> lock(e->mu);
  if (brush) {  // where the ray meets the hair now; a miss touches nothing
    const BrushHit hit = CastBrush(e->model, e->state, ray.origin, ray.direction, ray.radius);
    BrushHitToProto(hit, resp);
    if (hit.what == BrushHit::What::kNone || hit.what == BrushHit::What::kBody) {
      ApplyResultToProto(ApplyResult{}, static_cast<int>(e->state.bonds.size()), resp);
      return grpc::Status::OK;
    }
    region = Region::Sphere(hit.point, ray.radius, ray.falloff);
  }
  if (req.substance() == v1::FIXATIVE && !e->ReserveForStep()) return NoRoomToStep(*e, 0);
  ApplyResult r;
  const Status s = req.substance() == v1::WATER
                       ? ApplyWater(e->model, region, req.amount(), &e->state, &r)
                       : ApplyFixative(e->model, region, req.amount(), req.strength(), &e->state,
                                       e->workspace.get(), &r, limits_.max_hair_pairs);
  e->KeepScratchWithinBudget();
  if (!s.ok()) return ToGrpc(s);
  e->Publish();
  if (auto kept = Persist(e, true); !kept.ok()) return kept;
  ApplyResultToProto(r, static_cast<int>(e->state.bonds.size()), resp);
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::SetEnvironment(Ctx* ctx, const v1::SetEnvironmentRequest* req,
                                                   v1::SetEnvironmentResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = Find(ctx, req->name(), &e); !s.ok()) return s;
  return EnvironmentTo(e.get(), req->environment(), resp->mutable_environment());
}

grpc::Status HairSimulationService::EnvironmentTo(SessionEntry* e, const v1::Environment& in,
                                                  v1::Environment* out) {
  const v1::Dryer& dryer = in.dryer();
  AimRay ray;
  if (dryer.has_aim())
    if (auto s = DryerAimFromProto(dryer.aim(), &ray); !s.ok()) return ToGrpc(s);
  std::lock_guard<std::mutex> lock(e->mu);
  DryerAim aim;
  if (dryer.has_aim())
    aim = {AimPoint(e->model, e->state, ray.origin, ray.direction, ray.standoff), ray.direction};
  if (auto s = MergeEnvironment(in, &e->state.env, dryer.has_aim() ? &aim : nullptr); !s.ok())
    return ToGrpc(s);
  e->Publish();
  if (auto kept = Persist(e, true); !kept.ok()) return kept;
  if (out != nullptr) EnvironmentToProto(e->state.env, out);
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::SetHeadPose(Ctx* ctx, const v1::SetHeadPoseRequest* req,
                                                v1::SetHeadPoseResponse*) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = Find(ctx, req->name(), &e); !s.ok()) return s;
  HeadPose pose;
  if (auto s = HeadPoseFromProto(*req, &pose); !s.ok()) return ToGrpc(s);
  std::lock_guard<std::mutex> lock(e->mu);
  e->state.head_target = pose;
  // A head dragged on the picture sends tens of poses a second: kept at
  // most every kSaveEvery, the last by SaveUnsaved.
  return Persist(e.get(), false);
}

grpc::Status HairSimulationService::StepFor(Ctx* ctx, SessionEntry* e, const StepOptions& options,
                                            int steps, int* taken, StepProfile* total) {
  for (*taken = 0; *taken < steps; ++*taken) {
    // Between steps: stop on cancellation or a passed deadline, keeping the
    // steps already taken.
    if (ctx->IsCancelled())
      return {grpc::StatusCode::CANCELLED, "cancelled after " + std::to_string(*taken) + " steps"};
    if (e->removed) return Gone(*e);
    if (std::chrono::system_clock::now() > ctx->deadline())
      return {grpc::StatusCode::DEADLINE_EXCEEDED, "deadline passed after " +
                                                       std::to_string(*taken) + " of " +
                                                       std::to_string(steps) + " steps"};
    StepProfile p;
    if (auto s = StepOnce(e, options, *taken, &p); !s.ok()) return s;
    total->Accumulate(p);
    // Contacts are those of the last step.
    total->hair_contacts = p.hair_contacts;
    total->body_contacts = p.body_contacts;
  }
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::StepOnce(SessionEntry* e, const StepOptions& options, int taken,
                                             StepProfile* p) {
  if (!e->ReserveForStep()) return NoRoomToStep(*e, taken);
  const Status st = Step(e->model, options, e->workspace.get(), &e->state, p);
  e->KeepScratchWithinBudget();
  if (!st.ok()) return ToGrpc(st);
  e->Publish();
  if (metrics_ != nullptr) metrics_->Step(*p);
  return Persist(e, false);
}

grpc::Status HairSimulationService::StepSession(Ctx* ctx, const v1::StepSessionRequest* req,
                                                v1::StepSessionResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = Find(ctx, req->name(), &e); !s.ok()) return s;
  StepRequest step;
  if (auto s = StepRequestFromProto(*req, limits_, &step); !s.ok()) return ToGrpc(s);
  if (auto s = CheckStepWork(step.steps, e->model.NodeCount(), limits_); !s.ok()) return ToGrpc(s);
  std::lock_guard<std::mutex> lock(e->mu);
  StepProfile total;
  int taken = 0;
  const grpc::Status s = StepFor(ctx, e.get(), step.options, step.steps, &taken, &total);
  // The steps taken stand, whatever ended the call.
  const grpc::Status kept = taken > 0 ? Persist(e.get(), true) : grpc::Status::OK;
  if (!s.ok()) return s;
  if (!kept.ok()) return kept;
  StepResultToProto(e->state, taken, total, resp);
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::RenderCached(Ctx* ctx, SessionEntry* e,
                                                 const v1::RenderOptions& options,
                                                 v1::RenderFrameResponse* out) {
  RenderRequest rr;
  if (auto s = RenderOptionsFromProto(options, &rr); !s.ok()) return ToGrpc(s);
  const std::shared_ptr<RenderCache::Buffers> buffers = render_cache_.Get(*e);
  std::lock_guard<std::mutex> render_lock(buffers->mu);
  const grpc::Status s = Render([ctx] { return ctx->IsCancelled(); }, e, rr, buffers.get(), out);
  render_cache_.Keep(buffers.get());
  return s;
}

grpc::Status HairSimulationService::Render(const std::function<bool()>& cancelled, SessionEntry* e,
                                           const RenderRequest& request,
                                           RenderCache::Buffers* buffers,
                                           v1::RenderFrameResponse* out) {
  if (renderer_ == nullptr)
    return {grpc::StatusCode::UNAVAILABLE,
            "render: this server has no OpenGL context (see its log)"};
  RenderRequest rr = request;
  const auto t0 = Clock::now();
  // Strands and body under the session's lock; drawing and encoding after.
  {
    std::lock_guard<std::mutex> lock(e->mu);
    // Only the strands the view's level of detail may draw.
    BuildViewStrands(rr.scene, e->model, e->state, kStrandSubdivisions, e->workspace->pool(),
                     &buffers->wisp_stride, &buffers->strands);
    rr.scene.body = MakeBodyMesh(e->model.body, e->state.head_pose);
    out->set_simulated_time(e->state.time);
  }
  rr.scene.strands = &buffers->strands;
  const double geometry_ms = MsSince(t0);
  RenderTimings rt;
  {
    MemoryBudget::Reservation frame;
    if (auto s = ReserveFrame(rr.scene, &frame); !s.ok()) return s;
    const auto asked = Clock::now();
    if (auto s =
            renderer_->Render(rr.scene, &buffers->image, &rt, std::chrono::seconds(30), cancelled);
        !s.ok())
      return ToGrpc(s);
    if (metrics_ != nullptr)  // what the call waited beyond the frame's own passes
      metrics_->Render(
          rt, std::chrono::duration<double>(Clock::now() - asked).count() - rt.total_ms / 1000.0);
  }
  const auto t1 = Clock::now();
  Image reduced;
  if (rr.supersample > 1)
    if (auto s = DownsampleImage(buffers->image, rr.supersample, &reduced); !s.ok())
      return ToGrpc(s);
  if (auto s = ImageToProto(rr.supersample > 1 ? reduced : buffers->image, rr, out); !s.ok())
    return ToGrpc(s);
  RenderTimingsToProto(geometry_ms, rt, MsSince(t1), out->mutable_timings());
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::ReserveFrame(const RenderScene& scene,
                                                 MemoryBudget::Reservation* frame) {
  MemoryBudget* budget = sessions_->budget();
  const int64_t bytes = static_cast<int64_t>(scene.width) * scene.height * kRenderBytesPerPixel;
  if (budget == nullptr || budget->Reserve(bytes, frame)) return grpc::Status::OK;
  return {grpc::StatusCode::RESOURCE_EXHAUSTED,
          "render: a " + std::to_string(scene.width) + "x" + std::to_string(scene.height) +
              " frame needs ~" + std::to_string(bytes >> 20) +
              " MB while it renders, more than the server's memory budget has free; retry, or "
              "ask for a smaller frame"};
}

grpc::Status HairSimulationService::RenderFrame(Ctx* ctx, const v1::RenderFrameRequest* req,
                                                v1::RenderFrameResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = Find(ctx, req->name(), &e); !s.ok()) return s;
  return RenderCached(ctx, e.get(), req->options(), resp);
}

grpc::Status HairSimulationService::GetNodeStates(Ctx* ctx, const v1::GetNodeStatesRequest* req,
                                                  v1::GetNodeStatesResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = Find(ctx, req->name(), &e); !s.ok()) return s;
  std::lock_guard<std::mutex> lock(e->mu);
  WispRange range;
  if (auto s = WispRangeFromProto(*req, e->model, limits_.max_nodes_per_response, &range); !s.ok())
    return ToGrpc(s);
  NodeStatesToProto(e->model, e->state, range, resp);
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::CatchUp(Ctx* ctx, SessionEntry* e, const StepOptions& options,
                                            int catch_up, double wall, double* simulated,
                                            int* steps) {
  std::lock_guard<std::mutex> lock(e->mu);
  // At most catch_up steps (one second) per frame, so a stalled reader
  // cannot make one frame simulate for minutes.
  while (*simulated + options.dt <= wall + 1e-9 && *steps < catch_up) {
    if (ctx->IsCancelled()) return {grpc::StatusCode::CANCELLED, "stream cancelled"};
    if (e->removed) return Gone(*e);
    StepProfile p;
    if (auto s = StepOnce(e, options, *steps, &p); !s.ok()) return s;
    *simulated += options.dt;
    ++*steps;
  }
  if (*simulated + options.dt <= wall) *simulated = wall;  // drop what could not be caught up
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::StreamFrames(Ctx* ctx, const v1::StreamFramesRequest* req,
                                                 grpc::ServerWriter<StreamFramesResponse>* writer) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = Find(ctx, req->name(), &e); !s.ok()) return s;
  StreamRequest stream;
  if (auto s = StreamRequestFromProto(*req, limits_, &stream); !s.ok()) return ToGrpc(s);
  // One stream a session: each runs the session's clock, so two would run
  // it at twice real time.
  if (e->streaming.exchange(true))
    return {grpc::StatusCode::FAILED_PRECONDITION,
            "name: " + e->Name() + " already has a stream (one a session)"};
  const grpc::Status s = StreamLoop(ctx, e.get(), req->options(), stream, writer);
  e->streaming = false;
  return s;
}

grpc::Status HairSimulationService::StreamLoop(Ctx* ctx, SessionEntry* e,
                                               const v1::RenderOptions& options,
                                               const StreamRequest& stream,
                                               grpc::ServerWriter<StreamFramesResponse>* writer) {
  // Real time: the simulation advances with the wall clock, and each frame
  // renders the latest state. A slow reader blocks Write, the clock runs on,
  // and the next frame simply shows a later state (no queue builds up).
  const auto start = Clock::now();
  double simulated = 0.0;  // s
  for (int frame = 0; stream.max_frames == 0 || frame < stream.max_frames; ++frame) {
    const auto due = start + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(frame / stream.fps));
    if (auto s = WaitUntil(ctx, *e, due); !s.ok()) return s;
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    int steps = 0;
    if (auto s = CatchUp(ctx, e, stream.step, stream.catch_up, wall, &simulated, &steps); !s.ok())
      return s;
    StreamFramesResponse out;
    if (auto s = RenderCached(ctx, e, options, out.mutable_image()); !s.ok()) return s;
    StreamFrameToProto(frame, steps, &out);
    if (!writer->Write(out)) return {grpc::StatusCode::CANCELLED, "stream reader went away"};
  }
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::WaitUntil(Ctx* ctx, const SessionEntry& e,
                                              Clock::time_point due) {
  std::unique_lock<std::mutex> lock(shutdown_mu_);
  for (;;) {
    if (ctx->IsCancelled()) return {grpc::StatusCode::CANCELLED, "stream cancelled"};
    if (e.removed) return Gone(e);
    if (shutting_down_)
      return {grpc::StatusCode::UNAVAILABLE, "server: shutting down; open the stream again"};
    const auto now = Clock::now();
    if (now >= due) return grpc::Status::OK;
    shutdown_cv_.wait_until(lock, std::min(due, now + kWaitPoll));
  }
}

Status HairSimulationService::Keep(SessionEntry* e, bool force) {
  if (store_ == nullptr || e->removed || !e->persistent) return Status::Ok();
  const auto now = Clock::now();
  if (!force && now - e->saved_at < kSaveEvery) {
    e->unsaved = true;  // SaveUnsaved writes it
    return Status::Ok();
  }
  const Status s = store_->Save(*e);
  if (s.ok()) {
    e->saved_at = now;
    e->unsaved = false;
    return s;
  }
  std::cerr << "hairsimd: " << e->Name() << " not kept: " << s.message() << std::endl;
  // A full disk as it is; anything else the client can only retry.
  return {s.code() == StatusCode::kResourceExhausted ? s.code() : StatusCode::kUnavailable,
          "state: " + e->Name() + " could not be kept on disk (" + s.message() + ")"};
}

void HairSimulationService::SaveUnsaved() {
  if (store_ == nullptr) return;
  for (const std::shared_ptr<SessionEntry>& e : sessions_->All()) {
    std::unique_lock<std::mutex> lock(e->mu, std::try_to_lock);  // busy: its call saves it
    if (lock.owns_lock() && e->unsaved) (void)Keep(e.get(), true);
  }
}

grpc::Status HairSimulationService::Persist(SessionEntry* e, bool force) {
  // The change holds in memory; the next change tries to keep it again.
  const Status s = Keep(e, force);
  return s.ok()
             ? grpc::Status::OK
             : ToGrpc({s.code(),
                       s.message() + ": the change holds until the server restarts; retry later"});
}

grpc::Status HairSimulationService::KeepNew(SessionEntry* e, const std::string& tenant) {
  const Status s = Keep(e, true);
  if (s.ok()) return grpc::Status::OK;
  (void)sessions_->Delete(e->Name(), tenant);
  return ToGrpc({s.code(), s.message() + ", so it was not made; retry later"});
}

grpc::Status HairSimulationService::NoRoomToStep(const SessionEntry& e, int taken) {
  return {grpc::StatusCode::RESOURCE_EXHAUSTED,
          "step: the server's memory budget has no room for " + e.Name() +
              "'s step scratch now (after " + std::to_string(taken) + " steps); retry"};
}

grpc::Status HairSimulationService::Gone(const SessionEntry& e) {
  return {grpc::StatusCode::NOT_FOUND, "name: " + e.Name() + " was deleted"};
}

void HairSimulationService::BeginShutdown() {
  if (jobs_ != nullptr) jobs_->Shutdown();  // jobs stop at their next step, to run after a restart
  {
    std::lock_guard<std::mutex> lock(shutdown_mu_);
    shutting_down_ = true;
  }
  shutdown_cv_.notify_all();
}

grpc::Status HairSimulationService::ExportSnapshot(Ctx* ctx, const v1::ExportSnapshotRequest* req,
                                                   v1::ExportSnapshotResponse* resp) {
  std::shared_ptr<SessionEntry> e;
  if (auto s = Find(ctx, req->name(), &e); !s.ok()) return s;
  std::lock_guard<std::mutex> lock(e->mu);
  resp->set_snapshot(SerializeSnapshot(e->model, e->state));
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::ExportStrands(Ctx* ctx, const v1::ExportStrandsRequest* req,
                                                  v1::ExportStrandsResponse* resp) {
  ExportRequest er;
  if (auto s = ExportRequestFromProto(*req, &er); !s.ok()) return ToGrpc(s);
  std::shared_ptr<SessionEntry> e;
  if (auto s = Find(ctx, req->name(), &e); !s.ok()) return s;
  // Position, thickness and colour: at most 28 bytes a point in any format.
  const size_t points = ExportedPointCount(e->model, er.source, er.subdivisions);
  if (points * 28 > limits_.max_export_bytes)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            "source: " + std::to_string(points) + " points would pass the " +
                std::to_string(limits_.max_export_bytes >> 20) +
                " MB a response may hold (export the skeletons, or fewer subdivisions)"};
  StrandSet strands;
  {
    std::lock_guard<std::mutex> lock(e->mu);
    ExportStrandSet(e->model, e->state, er.source, er.subdivisions, e->workspace->pool(), &strands);
    resp->set_simulated_time(e->state.time);
  }
  if (auto s = WriteHairFile(er.format, strands, resp->mutable_file()); !s.ok()) return ToGrpc(s);
  resp->set_strand_count(strands.StrandCount());
  resp->set_point_count(static_cast<int64_t>(strands.PointCount()));
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::ImportSnapshot(Ctx* ctx, const v1::ImportSnapshotRequest* req,
                                                   v1::ImportSnapshotResponse* resp) {
  Caller caller;  // the snapshot becomes a session of the caller's tenant
  if (auto s = Authenticate(ctx, &caller); !s.ok()) return s;
  if (req->snapshot().size() > limits_.max_snapshot_bytes)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            "snapshot: " + std::to_string(req->snapshot().size()) + " bytes, over the " +
                std::to_string(limits_.max_snapshot_bytes) + " the largest legal one takes"};
  // The declared groom must fit before its model is built.
  GroomDef groom;
  if (auto s = ReadSnapshotGroom(req->snapshot(), &groom); !s.ok()) return ToGrpc(s);
  if (auto s = sessions_->CheckFits(groom, caller); !s.ok()) return ToGrpc(s);
  std::shared_ptr<SessionEntry> e;
  Status added = Status::Ok();
  {
    // A few imports at a time: each builds a model beside the sessions.
    const ImportSlot slot(&imports_, limits_.max_concurrent_imports);
    if (auto s = slot.Refusal("snapshot", limits_.max_concurrent_imports); !s.ok()) return s;
    HairModel m;
    HairState st;
    const Status read = DeserializeSnapshot(req->snapshot(), &m, &st);
    added = read.ok()
                ? sessions_->Import(std::move(m), std::move(st), req->session_id(), &e, caller)
                : read;
  }
  if (!added.ok()) return ToGrpc(added);
  {
    std::lock_guard<std::mutex> lock(e->mu);
    if (auto kept = KeepNew(e.get(), caller.tenant); !kept.ok()) return kept;
  }
  SessionToProto(*e, sessions_->pod(), resp->mutable_session());
  return grpc::Status::OK;
}

}  // namespace hairsim
