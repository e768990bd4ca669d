// The batch-job calls and the workers that run the jobs: each job steps
// and renders its own session (outside the table) through the same work
// as StepSession, ApplySubstance, SetEnvironment and RenderFrame, so a
// job's frame is the frame those calls would give.
#include <algorithm>
#include <optional>

#include "import_slot.h"
#include "service.h"

namespace hairsim {

namespace {

grpc::Status Cancelled(int frame) {
  return {grpc::StatusCode::CANCELLED, "cancelled at frame " + std::to_string(frame)};
}

}  // namespace

grpc::Status HairSimulationService::JobCaller(Ctx* ctx, Caller* caller) const {
  if (jobs_ == nullptr) return {grpc::StatusCode::UNAVAILABLE, "jobs: this server keeps no jobs"};
  return Authenticate(ctx, caller);
}

grpc::Status HairSimulationService::CreateJob(Ctx* ctx, const v1::CreateJobRequest* req,
                                              v1::Job* resp) {
  Caller caller;
  if (auto s = JobCaller(ctx, &caller); !s.ok()) return s;
  if (renderer_ == nullptr)
    return {grpc::StatusCode::UNAVAILABLE,
            "render: this server has no OpenGL context (see its log); a job renders every frame"};
  JobPlan plan;
  {
    // A groom file is imported in one of the few slots.
    std::optional<ImportSlot> slot;
    if (req->spec().session().groom().has_file()) {
      slot.emplace(&imports_, limits_.max_concurrent_imports);
      if (auto s = slot->Refusal("spec.session.groom.file", limits_.max_concurrent_imports);
          !s.ok())
        return s;
    }
    if (auto s = JobPlanFromProto(req->spec(), limits_, &plan); !s.ok()) return ToGrpc(s);
  }
  if (auto s = sessions_->CheckSize(plan.groom); !s.ok()) return ToGrpc(s);
  return ToGrpc(jobs_->Add(req->spec(), std::move(plan), req->job_id(), caller.tenant, resp));
}

grpc::Status HairSimulationService::GetJob(Ctx* ctx, const v1::GetJobRequest* req, v1::Job* resp) {
  Caller caller;
  if (auto s = JobCaller(ctx, &caller); !s.ok()) return s;
  std::shared_ptr<JobEntry> j;
  if (auto s = jobs_->Get(req->name(), caller.tenant, &j); !s.ok()) return ToGrpc(s);
  JobToProto(*j, resp);
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::ListJobs(Ctx* ctx, const v1::ListJobsRequest* req,
                                             v1::ListJobsResponse* resp) {
  Caller caller;
  if (auto s = JobCaller(ctx, &caller); !s.ok()) return s;
  int size = 0;
  if (auto s = PageSizeFromProto(req->page_size(), &size); !s.ok()) return ToGrpc(s);
  bool more = false;
  const auto list = jobs_->List(req->page_token(), size, &more, caller.tenant);
  for (const auto& j : list) JobToProto(*j, resp->add_jobs());
  if (more && !list.empty()) resp->set_next_page_token(list.back()->id);
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::CancelJob(Ctx* ctx, const v1::CancelJobRequest* req,
                                              v1::Job* resp) {
  Caller caller;
  if (auto s = JobCaller(ctx, &caller); !s.ok()) return s;
  std::shared_ptr<JobEntry> j;
  if (auto s = jobs_->Cancel(req->name(), caller.tenant, &j); !s.ok()) return ToGrpc(s);
  JobToProto(*j, resp);
  return grpc::Status::OK;
}

grpc::Status HairSimulationService::DeleteJob(Ctx* ctx, const v1::DeleteJobRequest* req,
                                              v1::DeleteJobResponse*) {
  Caller caller;
  if (auto s = JobCaller(ctx, &caller); !s.ok()) return s;
  return ToGrpc(jobs_->Delete(req->name(), caller.tenant));
}

grpc::Status HairSimulationService::ListJobFrames(Ctx* ctx, const v1::ListJobFramesRequest* req,
                                                  grpc::ServerWriter<v1::JobFrame>* writer) {
  Caller caller;
  if (auto s = JobCaller(ctx, &caller); !s.ok()) return s;
  std::shared_ptr<JobEntry> j;
  if (auto s = jobs_->Get(req->name(), caller.tenant, &j); !s.ok()) return ToGrpc(s);
  // A follower waits as long as the job runs: one of the few long calls.
  std::optional<LongCalls::LongCall> place;
  if (req->follow()) {
    place.emplace(&long_calls_, caller.tenant, "follow");
    if (!place->status().ok()) return place->status();
  }
  const JobPlan& plan = j->plan;
  if (req->start_frame() < 0 || req->start_frame() > plan.frames)
    return {grpc::StatusCode::INVALID_ARGUMENT,
            "start_frame: must be in [0, " + std::to_string(plan.frames) + "]"};
  // Waits, under j->mu, until `ready`; the status to end the stream with
  // when it must end first: no more frames (or not following), the job
  // deleted, the caller or the server leaving.
  auto wait = [&](int f, const auto& ready) -> std::optional<grpc::Status> {
    std::unique_lock<std::mutex> lock(j->mu);
    while (!ready()) {
      if (j->removed)
        return grpc::Status(grpc::StatusCode::NOT_FOUND, "name: " + j->Name() + " was deleted");
      if (j->done() || !req->follow()) return grpc::Status::OK;  // no more frames
      if (ctx->IsCancelled()) return grpc::Status(grpc::StatusCode::CANCELLED, "cancelled");
      if (jobs_->shutting_down())
        return grpc::Status(
            grpc::StatusCode::UNAVAILABLE,
            "server: shutting down; list the frames again from " + std::to_string(f));
      j->changed.wait_for(lock, kWaitPoll);
    }
    return std::nullopt;
  };
  for (int f = req->start_frame(); f < plan.frames; ++f) {
    const auto has_frame = [&] { return j->frames_done > f; };
    if (const auto end = wait(f, has_frame)) return *end;
    v1::JobFrame out;
    if (auto s = jobs_->ReadFrame(*j, f, out.mutable_image()); !s.ok()) return ToGrpc(s);
    out.set_frame(f);
    out.set_simulated_time((f + 1) / plan.fps);
    out.set_encoding(plan.render.encoding);
    out.set_width(plan.render.scene.width / plan.render.supersample);
    out.set_height(plan.render.scene.height / plan.render.supersample);
    if (!writer->Write(out)) return {grpc::StatusCode::CANCELLED, "reader went away"};
  }
  // A followed stream ends once the job has: the frames are all there a
  // moment before the job says it succeeded, and a client that asks for
  // the job when the stream ends must find it done.
  const auto finished = [&] { return j->done(); };
  if (req->follow())
    if (const auto end = wait(plan.frames, finished)) return *end;
  return grpc::Status::OK;
}

void HairSimulationService::JobWorker() {
  while (std::shared_ptr<JobEntry> j = jobs_->NextQueued()) RunJob(j.get());
}

void HairSimulationService::RunJob(JobEntry* j) {
  const JobPlan& plan = j->plan;
  std::shared_ptr<SessionEntry> e;
  if (Status s = sessions_->CreateDetached(plan.groom, plan.preset, plan.env, plan.material,
                                           "job." + j->id, Caller{j->tenant}, &e);
      !s.ok()) {
    const grpc::Status g = ToGrpc(s);
    jobs_->Finish(j, v1::Job::FAILED, g.error_code(), "session: " + g.error_message());
    return;
  }
  RenderCache::Buffers buffers;  // the job's own, reused frame to frame
  for (int k = 0; k < plan.frames; ++k) {
    const grpc::Status s = JobFrame(j, e.get(), k, &buffers);
    if (jobs_->shutting_down()) return;  // still RUNNING on disk: it runs again after a restart
    if (j->cancel) {
      jobs_->Finish(j, v1::Job::CANCELLED, grpc::StatusCode::CANCELLED,
                    "cancelled at frame " + std::to_string(k));
      return;
    }
    if (!s.ok()) {
      jobs_->Finish(j, v1::Job::FAILED, s.error_code(),
                    "frame " + std::to_string(k) + ": " + s.error_message());
      return;
    }
  }
  jobs_->Finish(j, v1::Job::SUCCEEDED, grpc::StatusCode::OK, "");
}

grpc::Status HairSimulationService::JobFrame(JobEntry* j, SessionEntry* e, int k,
                                             RenderCache::Buffers* buffers) {
  const JobPlan& plan = j->plan;
  // The frame's events, in the order given (event_order is by frame).
  const auto frame_of = [&](int idx) { return j->spec.events(idx).frame(); };
  auto it = std::lower_bound(plan.event_order.begin(), plan.event_order.end(), k,
                             [&](int idx, int frame) { return frame_of(idx) < frame; });
  for (; it != plan.event_order.end() && frame_of(*it) == k; ++it) {
    const v1::JobEvent& ev = j->spec.events(*it);
    grpc::Status s;
    if (ev.has_apply()) {
      v1::ApplySubstanceResponse ignored;
      s = ApplyTo(e, ev.apply(), &ignored);
    } else {
      s = EnvironmentTo(e, ev.environment(), nullptr);
    }
    if (!s.ok())
      return {s.error_code(), "events[" + std::to_string(*it) + "]: " + s.error_message()};
  }
  for (int step = 0; step < plan.steps_per_frame; ++step) {
    if (j->cancel || jobs_->shutting_down()) return Cancelled(k);
    std::lock_guard<std::mutex> lock(e->mu);
    if (!plan.head_path.empty())
      e->state.head_target = HeadAt(plan.head_path, k - 1 + (step + 1.0) / plan.steps_per_frame);
    StepProfile p;
    if (auto s = StepOnce(e, plan.step, k * plan.steps_per_frame + step, &p); !s.ok()) return s;
  }
  RenderRequest rr = plan.render;
  if (!plan.camera_path.empty()) rr.scene.camera = CameraAt(plan.camera_path, k);
  v1::RenderFrameResponse frame;
  if (auto s =
          Render([this, j] { return j->cancel || jobs_->shutting_down(); }, e, rr, buffers, &frame);
      !s.ok())
    return s;
  return ToGrpc(jobs_->WriteFrame(j, k, frame.image()));
}

}  // namespace hairsim
