// The gRPC service: a thin layer that validates requests, converts them
// (convert.h), calls the core under the session's lock and converts back.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>

#include <functional>
#include <thread>
#include <vector>

#include "convert.h"
#include "hairsim/renderer/render_pool.h"
#include "hairsim/v1/hairsim.grpc.pb.h"
#include "idle_watch.h"
#include "job_table.h"
#include "long_calls.h"
#include "observer.h"
#include "render_cache.h"
#include "service_limits.h"
#include "session_manager.h"
#include "session_store.h"
#include "tenants.h"

namespace hairsim {

class HairSimulationService final : public v1::HairSimulation::Service {
 public:
  // `renderer` may be null (no GL): rendering calls then return UNAVAILABLE.
  // `tenants` may be null: a server without tenants (every call allowed,
  // all sessions in one scope). `store` may be null: sessions live in
  // memory only. `jobs` may be null: the job calls return UNAVAILABLE;
  // else limits.job_workers threads run its jobs until the service goes.
  HairSimulationService(SessionManager* sessions, RenderPool* renderer, ServiceLimits limits = {},
                        const TenantRegistry* tenants = nullptr, SessionStore* store = nullptr,
                        Metrics* metrics = nullptr, JobTable* jobs = nullptr);
  ~HairSimulationService() override;
  // While not ready (the server restoring its sessions and jobs), every
  // call is UNAVAILABLE. Ready when made.
  void SetReady(bool ready) { ready_ = ready; }
  // Writes every session whose save was put off (hairsimd's housekeeping,
  // every 5 s: a stream's or a dragged head's last seconds are kept too).
  void SaveUnsaved();
  // How often a session that keeps stepping (a long call, a stream) is
  // written to the state dir; every other change is written at once.
  static constexpr std::chrono::seconds kSaveEvery{5};

  using Ctx = grpc::ServerContext;
  grpc::Status CreateSession(Ctx*, const v1::CreateSessionRequest*,
                             v1::CreateSessionResponse*) override;
  grpc::Status GetSession(Ctx*, const v1::GetSessionRequest*, v1::GetSessionResponse*) override;
  grpc::Status UploadGroom(Ctx*, grpc::ServerReader<v1::UploadGroomRequest>*,
                           v1::CreateSessionResponse*) override;
  grpc::Status ListSessions(Ctx*, const v1::ListSessionsRequest*,
                            v1::ListSessionsResponse*) override;
  grpc::Status DeleteSession(Ctx*, const v1::DeleteSessionRequest*,
                             v1::DeleteSessionResponse*) override;
  grpc::Status ApplySubstance(Ctx*, const v1::ApplySubstanceRequest*,
                              v1::ApplySubstanceResponse*) override;
  grpc::Status SetEnvironment(Ctx*, const v1::SetEnvironmentRequest*,
                              v1::SetEnvironmentResponse*) override;
  grpc::Status SetHeadPose(Ctx*, const v1::SetHeadPoseRequest*, v1::SetHeadPoseResponse*) override;
  grpc::Status StepSession(Ctx*, const v1::StepSessionRequest*, v1::StepSessionResponse*) override;
  grpc::Status RenderFrame(Ctx*, const v1::RenderFrameRequest*, v1::RenderFrameResponse*) override;
  grpc::Status GetNodeStates(Ctx*, const v1::GetNodeStatesRequest*,
                             v1::GetNodeStatesResponse*) override;
  grpc::Status StreamFrames(Ctx*, const v1::StreamFramesRequest*,
                            grpc::ServerWriter<v1::StreamFramesResponse>*) override;
  grpc::Status ExportSnapshot(Ctx*, const v1::ExportSnapshotRequest*,
                              v1::ExportSnapshotResponse*) override;
  grpc::Status ImportSnapshot(Ctx*, const v1::ImportSnapshotRequest*,
                              v1::ImportSnapshotResponse*) override;
  grpc::Status ExportStrands(Ctx*, const v1::ExportStrandsRequest*,
                             v1::ExportStrandsResponse*) override;
  // Batch jobs (service_jobs.cc).
  grpc::Status CreateJob(Ctx*, const v1::CreateJobRequest*, v1::Job*) override;
  grpc::Status GetJob(Ctx*, const v1::GetJobRequest*, v1::Job*) override;
  grpc::Status ListJobs(Ctx*, const v1::ListJobsRequest*, v1::ListJobsResponse*) override;
  grpc::Status CancelJob(Ctx*, const v1::CancelJobRequest*, v1::Job*) override;
  grpc::Status DeleteJob(Ctx*, const v1::DeleteJobRequest*, v1::DeleteJobResponse*) override;
  grpc::Status ListJobFrames(Ctx*, const v1::ListJobFramesRequest*,
                             grpc::ServerWriter<v1::JobFrame>*) override;

  // Streams end (UNAVAILABLE) at their next wait: called before the server
  // drains its calls, so a stream does not hold up shutdown.
  void BeginShutdown();
  // How often a stream's wait between frames looks at its call, its
  // session and the server.
  static constexpr std::chrono::milliseconds kWaitPoll{50};

 private:
  using Clock = std::chrono::steady_clock;
  // CreateSession's work, for a groom file of at most max_file_bytes.
  grpc::Status Create(Ctx* ctx, const v1::CreateSessionRequest& req, size_t max_file_bytes,
                      v1::CreateSessionResponse* resp);
  // The caller's tenant from its bearer token, or UNAUTHENTICATED.
  grpc::Status Authenticate(Ctx* ctx, Caller* caller) const;
  // Session `name` of the caller's tenant (NOT_FOUND for another's).
  grpc::Status Find(Ctx* ctx, const std::string& name, std::shared_ptr<SessionEntry>* e) const;
  // Renders a session's current state with its kept buffers (RenderFrame,
  // StreamFrames).
  grpc::Status RenderCached(Ctx* ctx, SessionEntry* e, const v1::RenderOptions& options,
                            v1::RenderFrameResponse* out);
  // Renders a session's current state into `buffers` (held by the caller):
  // geometry under the session's lock, drawing after; stops early when
  // `cancelled` says so.
  grpc::Status Render(const std::function<bool()>& cancelled, SessionEntry* e,
                      const RenderRequest& request, RenderCache::Buffers* buffers,
                      v1::RenderFrameResponse* out);
  // ApplySubstance's and SetEnvironment's work on a session found (its
  // lock not held), shared with the jobs' events.
  grpc::Status ApplyTo(SessionEntry* e, const v1::ApplySubstanceRequest& req,
                       v1::ApplySubstanceResponse* resp);
  grpc::Status EnvironmentTo(SessionEntry* e, const v1::Environment& in, v1::Environment* out);
  // A job worker: runs queued jobs until the table shuts down.
  void JobWorker();
  // Runs job j from frame 0; ends it unless the server is shutting down.
  void RunJob(JobEntry* j);
  // Frame k of job j on its session e: events, steps, picture, kept.
  grpc::Status JobFrame(JobEntry* j, SessionEntry* e, int k, RenderCache::Buffers* buffers);
  // UNAVAILABLE when the server keeps no jobs, else the caller's tenant.
  grpc::Status JobCaller(Ctx* ctx, Caller* caller) const;
  // The frames of a stream that holds the session's clock.
  grpc::Status StreamLoop(Ctx* ctx, SessionEntry* e, const v1::RenderOptions& options,
                          const StreamRequest& stream,
                          grpc::ServerWriter<v1::StreamFramesResponse>* writer);
  // Until `due`, or sooner with the status that ends the call: cancelled,
  // the session deleted, the server shutting down.
  grpc::Status WaitUntil(Ctx* ctx, const SessionEntry& e, Clock::time_point due);
  // The budget's bytes for a frame while it renders, or RESOURCE_EXHAUSTED.
  grpc::Status ReserveFrame(const RenderScene& scene, MemoryBudget::Reservation* frame);
  // RESOURCE_EXHAUSTED for a step the memory budget has no room for.
  static grpc::Status NoRoomToStep(const SessionEntry& e, int taken);
  // Writes session e to the state dir (with e->mu held): at once when
  // `force`, else only when kSaveEvery has passed since its last write.
  // Saves e (its lock held) when it has a store: always when `force`, else
  // at most every kSaveEvery. A failed save is Unavailable (a full disk:
  // ResourceExhausted) naming the session and the reason.
  Status Keep(SessionEntry* e, bool force);
  // Keep after a change, which holds in memory when the save fails.
  grpc::Status Persist(SessionEntry* e, bool force);
  // Keep for a session just made, which is deleted when the save fails:
  // a session is durable once its create returns.
  grpc::Status KeepNew(SessionEntry* e, const std::string& tenant);
  // NOT_FOUND for a session deleted while a call ran on it.
  static grpc::Status Gone(const SessionEntry& e);
  // Advances the session `steps` steps (its lock held), stopping between
  // steps on cancellation or a passed deadline; *taken counts the steps made.
  grpc::Status StepFor(Ctx* ctx, SessionEntry* e, const StepOptions& options, int steps, int* taken,
                       StepProfile* total);
  // One step of session e (its lock held) with what every step owes: room
  // in the memory budget for its scratch, then the summary, the state dir
  // and the metrics. `taken`: the call's steps so far, for the message.
  grpc::Status StepOnce(SessionEntry* e, const StepOptions& options, int taken, StepProfile* p);
  // Steps the session to the wall clock's `wall` seconds since the stream
  // began (*simulated: its time so far), at most `catch_up` steps.
  grpc::Status CatchUp(Ctx* ctx, SessionEntry* e, const StepOptions& options, int catch_up,
                       double wall, double* simulated, int* steps);

  SessionManager* sessions_;
  RenderPool* renderer_;
  ServiceLimits limits_;
  LongCalls long_calls_{limits_.long_calls_per_tenant, limits_.long_calls_in_all};
  IdleWatch upload_watch_{std::chrono::seconds(limits_.upload_idle_s)};
  const TenantRegistry* tenants_;
  SessionStore* store_;
  Metrics* metrics_;          // may be null
  RenderCache render_cache_;  // the sessions' render buffers
  std::atomic<bool> ready_{true};
  std::atomic<int> imports_{0};  // snapshot imports and groom uploads in progress (ImportSlot)
  JobTable* jobs_;               // may be null
  std::vector<std::thread> job_workers_;
  std::mutex shutdown_mu_;
  std::condition_variable shutdown_cv_;
  bool shutting_down_ = false;  // guarded by shutdown_mu_
};

}  // namespace hairsim
