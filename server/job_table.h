// Batch render jobs of one server: the table (ids, tenants, listing), the
// queue the service's job workers take from, and each job's files. Knows
// nothing of gRPC (the spec and record are hairsim.v1 messages, kept as
// the client sent them).
//
// A job is a directory DIR/{id}/: `tenant`, `groom` and `head` (a groom
// file's and a head mesh's bytes, when the spec has them), `job.pb` (the
// Job as last recorded: spec without those bytes, state, progress) and its
// frames, frame-000000.png and
// on (.jpg for JPEG). Records are written at each change of state and every
// kRecordEvery frames, crash-safely (atomic_file.h). At start-up Open
// restores every job it finds: a done one as it was; one that was queued
// or running is queued again from frame 0, since a job is deterministic
// and its frames come out the same bytes.
#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "convert.h"
#include "hairsim/v1/hairsim.pb.h"

namespace hairsim {

struct JobEntry {
  std::string id;      // "{pod}.{suffix}", or "{pod}.{tenant}.{chosen}"
  std::string tenant;  // "" without tenants; only it sees the job
  pb::JobSpec
      spec;      // as submitted, less a groom file's and head mesh's bytes; not changed after Add
  JobPlan plan;  // the spec converted; not changed after Add
  double create_time = 0;  // s since the Unix epoch
  std::string Name() const { return "jobs/" + id; }
  // Asked to stop (CancelJob, DeleteJob): the worker stops at its next step.
  std::atomic<bool> cancel{false};

  mutable std::mutex mu;
  std::condition_variable changed;  // a frame kept, or the job done
  // Guarded by mu.
  pb::Job::State state = pb::Job::QUEUED;
  int frames_done = 0;
  int64_t frame_bytes = 0;
  int error_code = 0;  // grpc::StatusCode
  std::string error_message;
  double end_time = 0;
  bool removed = false;  // deleted: followers stop
  bool done() const {    // mu held
    return state == pb::Job::SUCCEEDED || state == pb::Job::FAILED || state == pb::Job::CANCELLED;
  }
};

class JobTable {
 public:
  struct Limits {
    int max_jobs = 256;               // kept, done or not: DeleteJob makes room
    int max_pending_per_tenant = 16;  // queued or running
    // A job whose frames pass this fails (RESOURCE_EXHAUSTED), and so does
    // one whose next frame would leave under twice its size free on disk.
    int64_t max_job_bytes = int64_t{16} << 30;
    // Frames all jobs, and one tenant's, may keep (checked before each is
    // written): one tenant's shot cannot fill the disk for everyone.
    int64_t max_total_bytes = int64_t{8} << 30;
    // Seconds a done job (and its frames) is kept after it ends.
    double keep_done_s = 7 * 24 * 3600.0;
    int64_t max_tenant_bytes = int64_t{4} << 30;
  };
  static constexpr int kRecordEvery = 10;  // frames between records while running

  // Creates `dir` if need be; its jobs come back with RestoreAll.
  static Status Open(const std::string& dir, const std::string& pod, Limits limits,
                     std::unique_ptr<JobTable>* out);
  // Restores the jobs `dir` keeps (`log` gets a line for each that cannot
  // be), queueing the unfinished; `service_limits` converts their specs
  // again. Runs while the server listens, not serving yet (a job's groom
  // file and head mesh take seconds each to import again).
  void RestoreAll(const ServiceLimits& service_limits,
                  const std::function<void(const std::string&)>& log);
  ~JobTable();
  const std::string& dir() const { return dir_; }
  const Limits& limits() const { return limits_; }

  // A new queued job of `tenant` with an id from `client_id` (optional,
  // [a-z0-9-]{1,40}); its directory and first record are written. `created`
  // is that record: the job as it was queued, whatever a worker has done
  // with it since.
  Status Add(pb::JobSpec spec, JobPlan plan, const std::string& client_id,
             const std::string& tenant, pb::Job* created);
  // `name` is "jobs/{id}" of `tenant` (another tenant's is NOT_FOUND).
  Status Get(const std::string& name, const std::string& tenant,
             std::shared_ptr<JobEntry>* out) const;
  // Jobs of `tenant` with id > after, in id order, at most `limit`.
  std::vector<std::shared_ptr<JobEntry>> List(const std::string& after, int limit, bool* more,
                                              const std::string& tenant) const;
  // Asks a queued or running job to stop; a queued one is CANCELLED at once.
  Status Cancel(const std::string& name, const std::string& tenant, std::shared_ptr<JobEntry>* out);
  // Cancels the job and removes it and its files.
  Status Delete(const std::string& name, const std::string& tenant);
  // Deletes every job done more than `keep` seconds ago, with its frames
  // (Limits::keep_done_s; hairsimd's housekeeping calls it). Returns how
  // many.
  int DeleteExpired(double now);

  // The workers' side. The next queued job, now RUNNING, waiting for one;
  // null once the table is shutting down.
  std::shared_ptr<JobEntry> NextQueued();
  // Keeps frame `frame` (the next one) of a running job; RESOURCE_EXHAUSTED
  // past the job's byte limit or the disk's room.
  Status WriteFrame(JobEntry* j, int frame, const std::string& bytes);
  // Ends a job: SUCCEEDED (code 0), CANCELLED or FAILED.
  void Finish(JobEntry* j, pb::Job::State state, int code, const std::string& message);
  // The bytes of a kept frame.
  Status ReadFrame(const JobEntry& j, int frame, std::string* bytes) const;
  // NextQueued returns null from now on; running jobs stay RUNNING on disk
  // (and run again after a restart).
  void Shutdown();
  bool shutting_down() const { return shutting_down_; }

 private:
  JobTable(std::string dir, std::string pod, Limits limits)
      : dir_(std::move(dir)), pod_(std::move(pod)), limits_(limits) {}
  std::string JobDir(const JobEntry& j) const { return dir_ + "/" + j.id; }
  std::string FramePath(const JobEntry& j, int frame) const;
  // Writes the job's record (j->mu held) and returns it.
  pb::Job Record(const JobEntry& j) const;
  Status NewId(const std::string& client_id, const std::string& tenant, std::string* id) const;
  void Restore(const std::string& id, const ServiceLimits& service_limits,
               const std::function<void(const std::string&)>& log);

  const std::string dir_, pod_;
  const Limits limits_;
  mutable std::mutex mu_;
  std::condition_variable queued_;  // a job queued, or shutting down
  // Frame bytes kept, in all and per tenant. A leaf lock: taken with a
  // job's lock held, never the other way.
  std::mutex bytes_mu_;
  int64_t total_bytes_ = 0;
  std::map<std::string, int64_t> tenant_bytes_;
  // Takes `size` bytes of the budgets for `tenant` (ResourceExhausted
  // naming the budget when it would pass one); gives them back.
  Status ChargeBytes(const std::string& tenant, int64_t size);
  void ReleaseBytes(const std::string& tenant, int64_t size);
  std::map<std::string, std::shared_ptr<JobEntry>> jobs_;  // by id
  std::vector<std::shared_ptr<JobEntry>> queue_;           // FIFO of queued jobs
  std::atomic<bool> shutting_down_{false};
};

}  // namespace hairsim
