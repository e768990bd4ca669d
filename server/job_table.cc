#include "job_table.h"

#include <dirent.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>

#include "atomic_file.h"
#include "names.h"

namespace hairsim {

namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

Status Errno(const std::string& what) {
  return {StatusCode::kInternal, what + ": " + std::strerror(errno)};
}

// The spec's large byte fields and the files that keep them beside the
// record: the groom file's data ("groom") and the head mesh's ("head"),
// null where the spec has none (mutable_file() would make one).
std::array<std::pair<std::string*, const char*>, 2> Blobs(pb::JobSpec* spec) {
  pb::Groom* g = spec->mutable_session()->mutable_groom();
  return {{{g->has_file() ? g->mutable_file()->mutable_data() : nullptr, "groom"},
           {g->has_head_mesh() ? g->mutable_head_mesh()->mutable_data() : nullptr, "head"}}};
}

// Removes a job's directory and the files in it (it has no subdirectories).
void RemoveJobDir(const std::string& dir) {
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* ent = ::readdir(d)) {
      const std::string n = ent->d_name;
      if (n != "." && n != "..") ::unlink((dir + "/" + n).c_str());
    }
    ::closedir(d);
  }
  ::rmdir(dir.c_str());
}

}  // namespace

Status JobTable::Open(const std::string& dir, const std::string& pod, Limits limits,
                      std::unique_ptr<JobTable>* out) {
  if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST)
    return Errno("jobs: cannot create " + dir);
  if (DIR* d = ::opendir(dir.c_str()))
    ::closedir(d);
  else
    return Errno("jobs: cannot read " + dir);
  out->reset(new JobTable(dir, pod, limits));
  return Status::Ok();
}

void JobTable::RestoreAll(const ServiceLimits& service_limits,
                          const std::function<void(const std::string&)>& log) {
  std::vector<std::string> ids;
  if (DIR* d = ::opendir(dir_.c_str())) {
    while (const dirent* ent = ::readdir(d)) {
      const std::string n = ent->d_name;
      if (n != "." && n != ".." && ent->d_type == DT_DIR) ids.push_back(n);
    }
    ::closedir(d);
  }
  std::sort(ids.begin(), ids.end());
  for (const std::string& id : ids) Restore(id, service_limits, log);
}

void JobTable::Restore(const std::string& id, const ServiceLimits& service_limits,
                       const std::function<void(const std::string&)>& log) {
  const std::string jd = dir_ + "/" + id;
  std::string record, tenant;
  pb::Job job;
  auto j = std::make_shared<JobEntry>();
  if (!ReadWholeFile(jd + "/job.pb", &record) || !ReadWholeFile(jd + "/tenant", &tenant) ||
      !job.ParseFromString(record) || job.name() != "jobs/" + id) {
    log("jobs: " + id + " skipped: no readable record");
    return;
  }
  j->spec = std::move(*job.mutable_spec());
  j->state = job.state();  // j is not shared yet: no lock needed
  // A done job needs only its frames' count, rate and encoding, not its
  // session (whose groom file could take seconds to import again).
  const bool done = j->done();
  bool read = true;
  for (const auto& [blob, name] : Blobs(&j->spec))
    if (blob != nullptr && !done) read &= ReadWholeFile(jd + "/" + name, blob);
  if (!read) {
    log("jobs: " + id + " skipped: its groom file or head mesh is gone");
    return;
  }
  const Status planned = JobPlanFromProto(j->spec, service_limits, &j->plan, !done);
  for (const auto& [blob, name] : Blobs(&j->spec))
    if (blob != nullptr) blob->clear();
  if (!planned.ok()) {
    log("jobs: " + id + " skipped: " + planned.message());
    return;
  }
  j->id = id;
  j->tenant = tenant;
  j->create_time = job.create_time();
  if (done) {
    j->frames_done = job.frames_done();
    j->frame_bytes = job.frame_bytes();
    j->error_code = job.error_code();
    j->error_message = job.error_message();
    j->end_time = job.end_time();
  } else {
    j->state = pb::Job::QUEUED;  // from frame 0 again: the same frames
  }
  if (done) {
    // Kept frames count against the budgets, whatever they are now.
    std::lock_guard<std::mutex> lock(bytes_mu_);
    total_bytes_ += j->frame_bytes;
    tenant_bytes_[tenant] += j->frame_bytes;
  }
  std::lock_guard<std::mutex> lock(mu_);
  if (!done) queue_.push_back(j);
  jobs_[id] = j;
  queued_.notify_one();
}

JobTable::~JobTable() {
  Shutdown();
}

Status JobTable::NewId(const std::string& client_id, const std::string& tenant,
                       std::string* id) const {
  return NewResourceId(
      pod_, "job", client_id, tenant, [&](const std::string& i) { return jobs_.count(i) > 0; }, id);
}

Status JobTable::Add(pb::JobSpec spec, JobPlan plan, const std::string& client_id,
                     const std::string& tenant, pb::Job* created) {
  auto j = std::make_shared<JobEntry>();
  j->spec = std::move(spec);
  j->plan = std::move(plan);
  j->tenant = tenant;
  j->create_time = Now();
  std::lock_guard<std::mutex> lock(mu_);
  if (shutting_down_) return {StatusCode::kUnavailable, "jobs: the server is shutting down"};
  if (static_cast<int>(jobs_.size()) >= limits_.max_jobs)
    return {StatusCode::kResourceExhausted, "jobs: the server keeps its maximum of " +
                                                std::to_string(limits_.max_jobs) +
                                                " jobs (DeleteJob the ones whose frames you have)"};
  int pending = 0;
  for (const auto& q : queue_) pending += q->tenant == tenant;
  for (const auto& [id, other] : jobs_) {
    std::lock_guard<std::mutex> jl(other->mu);
    pending += other->tenant == tenant && other->state == pb::Job::RUNNING;
  }
  if (pending >= limits_.max_pending_per_tenant)
    return {StatusCode::kResourceExhausted,
            "jobs: " + std::to_string(pending) +
                " of this tenant's jobs are queued or running, its most; wait for one"};
  if (Status s = NewId(client_id, tenant, &j->id); !s.ok()) return s;
  const std::string jd = JobDir(*j);
  if (::mkdir(jd.c_str(), 0700) != 0) return Errno("jobs: cannot create " + jd);
  // A groom file and a head mesh apart from the record, which is written
  // again as the job runs.
  Status s = WriteAtomically(jd, jd + "/tenant", tenant, "jobs");
  for (const auto& [blob, name] : Blobs(&j->spec))
    if (s.ok() && blob != nullptr) s = WriteAtomically(jd, jd + "/" + name, *blob, "jobs");
  if (!s.ok()) {
    RemoveJobDir(jd);
    return s;
  }
  for (const auto& [blob, name] : Blobs(&j->spec))
    if (blob != nullptr) blob->clear();
  {
    std::lock_guard<std::mutex> jl(j->mu);
    *created = Record(*j);
  }
  jobs_[j->id] = j;
  queue_.push_back(std::move(j));
  queued_.notify_one();
  return Status::Ok();
}

Status JobTable::Get(const std::string& name, const std::string& tenant,
                     std::shared_ptr<JobEntry>* out) const {
  static const std::string kPrefix = "jobs/";
  if (name.compare(0, kPrefix.size(), kPrefix) != 0 || name.size() == kPrefix.size())
    return InvalidArgument("name: must be jobs/{id}, got " + Echo(name, 96));
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = jobs_.find(name.substr(kPrefix.size()));
  if (it == jobs_.end() || it->second->tenant != tenant)
    return {StatusCode::kNotFound, "name: no job " + Echo(name, 96)};
  *out = it->second;
  return Status::Ok();
}

std::vector<std::shared_ptr<JobEntry>> JobTable::List(const std::string& after, int limit,
                                                      bool* more, const std::string& tenant) const {
  std::vector<std::shared_ptr<JobEntry>> out;
  *more = false;
  std::lock_guard<std::mutex> lock(mu_);
  for (auto it = jobs_.upper_bound(after); it != jobs_.end(); ++it) {
    if (it->second->tenant != tenant) continue;
    if (static_cast<int>(out.size()) == limit) {
      *more = true;
      break;
    }
    out.push_back(it->second);
  }
  return out;
}

Status JobTable::Cancel(const std::string& name, const std::string& tenant,
                        std::shared_ptr<JobEntry>* out) {
  if (Status s = Get(name, tenant, out); !s.ok()) return s;
  JobEntry* j = out->get();
  j->cancel = true;
  bool was_queued = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    const auto it = std::find(queue_.begin(), queue_.end(), *out);
    if (it != queue_.end()) queue_.erase(it), was_queued = true;
  }
  if (was_queued) Finish(j, pb::Job::CANCELLED, 1 /* CANCELLED */, "cancelled before it ran");
  return Status::Ok();
}

Status JobTable::Delete(const std::string& name, const std::string& tenant) {
  std::shared_ptr<JobEntry> j;
  if (Status s = Cancel(name, tenant, &j); !s.ok()) return s;
  {
    std::lock_guard<std::mutex> lock(mu_);
    jobs_.erase(j->id);
  }
  {
    // A worker still on it writes nothing once it is removed.
    std::lock_guard<std::mutex> jl(j->mu);
    j->removed = true;
    RemoveJobDir(JobDir(*j));
    ReleaseBytes(j->tenant, j->frame_bytes);
  }
  j->changed.notify_all();
  return Status::Ok();
}

int JobTable::DeleteExpired(double now) {
  std::vector<std::pair<std::string, std::string>> expired;  // (name, tenant)
  {
    std::lock_guard<std::mutex> lock(mu_);
    for (const auto& [id, j] : jobs_) {
      std::lock_guard<std::mutex> jl(j->mu);
      if (j->done() && now - j->end_time > limits_.keep_done_s)
        expired.emplace_back("jobs/" + id, j->tenant);
    }
  }
  int deleted = 0;
  for (const auto& [name, tenant] : expired) deleted += Delete(name, tenant).ok();
  return deleted;
}

std::shared_ptr<JobEntry> JobTable::NextQueued() {
  std::unique_lock<std::mutex> lock(mu_);
  queued_.wait(lock, [&] { return shutting_down_ || !queue_.empty(); });
  if (shutting_down_) return nullptr;
  std::shared_ptr<JobEntry> j = queue_.front();
  queue_.erase(queue_.begin());
  lock.unlock();
  {
    std::lock_guard<std::mutex> jl(j->mu);
    j->state = pb::Job::RUNNING;
    j->frames_done = 0;
    ReleaseBytes(j->tenant, j->frame_bytes);  // its frames are written again
    j->frame_bytes = 0;
    Record(*j);
  }
  j->changed.notify_all();
  return j;
}

std::string JobTable::FramePath(const JobEntry& j, int frame) const {
  char name[32];
  std::snprintf(name, sizeof name, "/frame-%06d.%s", frame,
                j.plan.render.encoding == pb::JPEG ? "jpg" : "png");
  return JobDir(j) + name;
}

Status JobTable::ChargeBytes(const std::string& tenant, int64_t size) {
  std::lock_guard<std::mutex> lock(bytes_mu_);
  if (total_bytes_ + size > limits_.max_total_bytes)
    return {StatusCode::kResourceExhausted,
            "jobs: the frames would pass the " + std::to_string(limits_.max_total_bytes >> 20) +
                " MiB all jobs may keep on disk (--jobs-disk); DeleteJob the ones whose frames "
                "you have"};
  int64_t& mine = tenant_bytes_[tenant];
  if (mine + size > limits_.max_tenant_bytes)
    return {StatusCode::kResourceExhausted,
            "jobs: the frames would pass the " + std::to_string(limits_.max_tenant_bytes >> 20) +
                " MiB one tenant's jobs may keep on disk (--tenant-jobs-disk); DeleteJob the "
                "ones whose frames you have"};
  mine += size;
  total_bytes_ += size;
  return Status::Ok();
}

void JobTable::ReleaseBytes(const std::string& tenant, int64_t size) {
  std::lock_guard<std::mutex> lock(bytes_mu_);
  total_bytes_ -= size;
  if ((tenant_bytes_[tenant] -= size) <= 0) tenant_bytes_.erase(tenant);
}

Status JobTable::WriteFrame(JobEntry* j, int frame, const std::string& bytes) {
  std::unique_lock<std::mutex> jl(j->mu);
  if (j->removed) return {StatusCode::kCancelled, "job deleted"};
  const int64_t size = static_cast<int64_t>(bytes.size());
  if (j->frame_bytes + size > limits_.max_job_bytes)
    return {StatusCode::kResourceExhausted,
            "jobs: the frames pass the " + std::to_string(limits_.max_job_bytes >> 20) +
                " MB a job may keep (fewer or smaller frames, or JPEG)"};
  struct statvfs fs {};
  if (::statvfs(dir_.c_str(), &fs) == 0 &&
      static_cast<int64_t>(fs.f_bavail) * static_cast<int64_t>(fs.f_frsize) < 2 * size)
    return {StatusCode::kResourceExhausted, "jobs: the disk under " + dir_ + " is full"};
  if (Status s = ChargeBytes(j->tenant, size); !s.ok()) return s;
  if (Status s = WriteAtomically(JobDir(*j), FramePath(*j, frame), bytes, "jobs"); !s.ok()) {
    ReleaseBytes(j->tenant, size);
    return s;
  }
  j->frames_done = frame + 1;
  j->frame_bytes += size;
  if (j->frames_done % kRecordEvery == 0) Record(*j);
  jl.unlock();
  j->changed.notify_all();
  return Status::Ok();
}

void JobTable::Finish(JobEntry* j, pb::Job::State state, int code, const std::string& message) {
  {
    std::lock_guard<std::mutex> jl(j->mu);
    j->state = state;
    j->error_code = code;
    j->error_message = message;
    j->end_time = Now();
    if (!j->removed) Record(*j);
  }
  j->changed.notify_all();
}

Status JobTable::ReadFrame(const JobEntry& j, int frame, std::string* bytes) const {
  if (!ReadWholeFile(FramePath(j, frame), bytes))
    return {StatusCode::kNotFound, "frame " + std::to_string(frame) + " of " + j.Name() +
                                       " is gone (the job was deleted)"};
  return Status::Ok();
}

pb::Job JobTable::Record(const JobEntry& j) const {
  pb::Job record;
  JobToProtoLocked(j, &record);
  const std::string jd = JobDir(j);
  // A record that cannot be written leaves the last one: at worst the job
  // runs again after a restart.
  (void)WriteAtomically(jd, jd + "/job.pb", record.SerializeAsString(), "jobs");
  return record;
}

void JobTable::Shutdown() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    shutting_down_ = true;
  }
  queued_.notify_all();
}

}  // namespace hairsim
