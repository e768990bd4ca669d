// hairsimd: flags, the gRPC server, health and reflection, idle reaping and
// graceful shutdown on SIGINT/SIGTERM.
#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>
#include <grpcpp/resource_quota.h>
#include <malloc.h>
#include <unistd.h>

#include <condition_variable>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>

#include <prometheus/exposer.h>

#include <functional>

#include "flags.h"
#include "hairsim/sim/cpu_check.h"
#include "hairsim/sim/snapshot.h"
#include "observer.h"
#include "service.h"
#include "tls.h"
#include "token_gate.h"

namespace {

using hairsim::Flags;

int Usage(const std::string& why) {
  std::cerr << "hairsimd: " << why << "\n";
  hairsim::PrintUsage(std::cerr);
  return 2;
}

// A directory made at start and removed, with all in it, at exit: the
// jobs' frames of a server that keeps nothing on disk.
class TemporaryDir {
 public:
  bool Make() {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/hairsimd-jobs-XXXXXX";
    if (::mkdtemp(pattern.data()) == nullptr) return false;
    path_ = pattern;
    return true;
  }
  ~TemporaryDir() {
    std::error_code ignored;
    if (!path_.empty()) std::filesystem::remove_all(path_, ignored);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string DefaultPod() {
  const char* env = std::getenv("HAIRSIM_POD");
  if (env && *env) return env;
  char host[256] = {};
  return gethostname(host, sizeof host - 1) == 0 && host[0] ? host : "local";
}

// The largest message a call sends: a frame of 4096x4096 RGBA (PNG adds
// little even to noise) or the largest legal snapshot, and room for the
// rest of the message.
size_t MaxSendBytes(const hairsim::ServiceLimits& limits) {
  return std::max<size_t>(4096u * 4096u * 4u + (4096u * 4096u * 4u) / 64,
                          limits.max_snapshot_bytes) +
         (1u << 20);
}

// gRPC's own memory and connections, bounded (docs/DEPLOY.md): a quota on
// its buffers and threads, streams per connection, keepalive that drops
// dead peers, idle connections closed, messages no larger than a call needs.
void BoundServer(const hairsim::ServiceLimits& limits, grpc::ServerBuilder* builder) {
  grpc::ResourceQuota quota("hairsimd");
  quota.Resize(512u << 20);  // gRPC's buffers, bytes
  quota.SetMaxThreads(256);  // calls being served at once, streams included
  builder->SetResourceQuota(quota);
  builder->SetMaxReceiveMessageSize(static_cast<int>(limits.max_snapshot_bytes + (1u << 20)));
  builder->SetMaxSendMessageSize(static_cast<int>(MaxSendBytes(limits)));
  builder->AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, 16);
  builder->AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, 60'000);
  builder->AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 20'000);
  builder->AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 10'000);
  builder->AddChannelArgument(GRPC_ARG_HTTP2_MAX_PING_STRIKES, 3);
  builder->AddChannelArgument(GRPC_ARG_MAX_CONNECTION_IDLE_MS, 600'000);
}

// With `tenants`, every call but health's shows a tenant's token before
// its message is read (TokenGate).
std::unique_ptr<grpc::Server> StartServer(const Flags& f, const hairsim::ServiceLimits& limits,
                                          grpc::Service* service,
                                          const hairsim::TenantRegistry* tenants, int* port,
                                          std::unique_ptr<hairsim::CallObserverFactory> observer) {
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  std::shared_ptr<grpc::ServerCredentials> credentials;
  if (const hairsim::Status s = hairsim::ServerCredentialsFor(
          f.listen, {f.tls_cert, f.tls_key, f.tls_client_ca},
          tenants ? std::make_shared<hairsim::TokenGate>(tenants) : nullptr, &credentials);
      !s.ok()) {
    std::cerr << "hairsimd: " << s.message() << "\n";
    return nullptr;
  }
  grpc::ServerBuilder builder;
  builder.AddListeningPort(f.listen, credentials, port);
  builder.RegisterService(service);
  BoundServer(limits, &builder);
  std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> observers;
  observers.push_back(std::move(observer));
  builder.experimental().SetInterceptorCreators(std::move(observers));
  return builder.BuildAndStart();
}

// Serves until SIGINT or SIGTERM (blocked in every thread, taken here by
// sigwait), running `housekeeping` every 5 s meanwhile (idle reaping, the
// sessions' gauges) and reloading the tenants on SIGHUP.
void ServeUntilSignal(grpc::Server* server, hairsim::HairSimulationService* service,
                      const sigset_t& signals, const std::function<void()>& housekeeping,
                      hairsim::TenantRegistry* tenants, const std::string& tenants_file) {
  std::mutex stop_mu;
  std::condition_variable stop_cv;
  bool stopping = false;
  std::thread reaper([&] {
    std::unique_lock<std::mutex> lock(stop_mu);
    while (!stop_cv.wait_for(lock, std::chrono::seconds(5), [&] { return stopping; }))
      housekeeping();
  });
  // Graceful shutdown: NOT_SERVING first, then finish in-flight calls (10 s).
  std::thread waiter([&] {
    int sig = 0;
    // SIGHUP reloads the tenants' file; a file that fails keeps the old table.
    while (sigwait(&signals, &sig) == 0 && sig == SIGHUP) {
      if (tenants == nullptr) continue;
      const hairsim::Status s = tenants->Load(tenants_file);
      std::cout << "hairsimd: SIGHUP: "
                << (s.ok() ? std::to_string(tenants->size()) + " tenants"
                           : s.message() + "; the tenants in force stay")
                << std::endl;
    }
    std::cout << "hairsimd: signal " << sig << ", shutting down" << std::endl;
    server->GetHealthCheckService()->SetServingStatus(false);
    service->BeginShutdown();  // streams end now, not at the drain's deadline
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(10));
  });
  server->Wait();
  {
    std::lock_guard<std::mutex> lock(stop_mu);
    stopping = true;
  }
  stop_cv.notify_all();
  reaper.join();
  waiter.join();
}

hairsim::SessionLimits SessionLimitsOf(const Flags& f) {
  hairsim::SessionLimits limits;
  limits.max_sessions = f.max_sessions;
  limits.max_total_nodes = f.max_total_nodes;
  limits.step_threads = f.threads;
  return limits;
}

// Opens the state dir and restores the sessions it keeps.
// The sessions `store` keeps, back in `sessions`; then it follows them.
void RestoreSessions(const std::string& dir, hairsim::SessionManager* sessions,
                     hairsim::SessionStore* store) {
  const int restored = store->LoadAll(
      [&](const std::string& id, const std::string& tenant, const std::string& preset,
          hairsim::HairModel model, hairsim::HairState state) {
        return sessions->Restore(id, tenant, preset, std::move(model), std::move(state));
      },
      [](const std::string& line) { std::cout << "hairsimd: " << line << std::endl; });
  store->Attach(sessions);
  std::cout << "hairsimd: restored " << restored << " sessions from " << dir << std::endl;
}

}  // namespace

// The metrics' HTTP server on --metrics-listen (none when it is empty);
// the message names the flag when it cannot listen.
hairsim::Status StartMetrics(const std::string& addr, hairsim::Metrics* metrics,
                             hairsim::SessionManager* sessions,
                             std::unique_ptr<prometheus::Exposer>* exposer) {
  if (addr.empty()) return hairsim::Status::Ok();
  try {
    *exposer = std::make_unique<prometheus::Exposer>(addr);
  } catch (const std::exception& e) {
    return hairsim::InvalidArgument("--metrics-listen " + addr + ": " + e.what());
  }
  (*exposer)->RegisterCollectable(
      metrics->Scraped([sessions] { return sessions->CountByTenant(); }));
  return hairsim::Status::Ok();
}

int main(int argc, char** argv) {
  if (!hairsim::CpuRunsThisBuild()) return 1;
  // A session's arrays (hundreds of KB to MBs each) are mapped and
  // unmapped whole: a fixed threshold stops glibc raising it after the
  // first frees and keeping them in its heaps, where they outlive the
  // sessions that used them; few arenas keep the rest from scattering.
  mallopt(M_MMAP_THRESHOLD, 256 << 10);
  mallopt(M_ARENA_MAX, 4);
  Flags f;
  if (std::optional<int> exit_code = hairsim::ParseFlags(argc, argv, &f, std::cout, std::cerr))
    return *exit_code;
  if (f.pod.empty()) f.pod = DefaultPod();
  if (f.log_format != "text" && f.log_format != "json") return Usage("--log-format: text or json");

  // Signals are taken by one thread with sigwait; block them in every
  // thread started from here on.
  sigset_t signals;
  sigemptyset(&signals);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaddset(&signals, sig);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  hairsim::Metrics metrics;
  std::unique_ptr<hairsim::RenderPool> pool;
  if (f.render_contexts > 0) {
    const hairsim::Status s =
        hairsim::RenderPool::Create(f.render_contexts, f.render_platform, &pool);
    if (!s.ok()) std::cerr << "hairsimd: rendering disabled: " << s.message() << "\n";
  }
  hairsim::MemoryBudget budget(static_cast<int64_t>(f.memory_budget) << 20);
  hairsim::SessionManager sessions(f.pod, SessionLimitsOf(f), &budget);
  std::unique_ptr<prometheus::Exposer> exposer;
  if (const hairsim::Status s = StartMetrics(f.metrics_listen, &metrics, &sessions, &exposer);
      !s.ok())
    return Usage(s.message());
  hairsim::ServiceLimits service_limits;
  service_limits.max_snapshot_bytes = hairsim::MaxSnapshotBytes(
      SessionLimitsOf(f).max_nodes, SessionLimitsOf(f).max_imported_points);
  service_limits.max_imported_points = SessionLimitsOf(f).max_imported_points;
  std::unique_ptr<hairsim::TenantRegistry> tenants;
  if (!f.auth_tokens.empty()) {
    tenants = std::make_unique<hairsim::TenantRegistry>();
    if (const hairsim::Status s = tenants->Load(f.auth_tokens); !s.ok()) return Usage(s.message());
  }
  std::unique_ptr<hairsim::SessionStore> store;
  if (!f.state_dir.empty())
    if (const hairsim::Status s = hairsim::SessionStore::Open(f.state_dir, &store); !s.ok())
      return Usage(s.message());
  service_limits.job_workers = f.job_workers;
  service_limits.upload_idle_s = f.upload_idle_timeout;
  TemporaryDir scratch_jobs;
  std::string jobs_dir = f.jobs_dir;
  if (jobs_dir.empty() && !f.state_dir.empty()) jobs_dir = f.state_dir + "/jobs";
  if (jobs_dir.empty()) {
    if (!scratch_jobs.Make()) return Usage("jobs: cannot make a temporary directory (TMPDIR)");
    jobs_dir = scratch_jobs.path();
  }
  std::unique_ptr<hairsim::JobTable> jobs;
  hairsim::JobTable::Limits job_limits;
  job_limits.max_total_bytes = int64_t{f.jobs_disk} << 20;
  job_limits.max_tenant_bytes = int64_t{f.tenant_jobs_disk} << 20;
  job_limits.keep_done_s = f.keep_jobs;
  if (const hairsim::Status s = hairsim::JobTable::Open(jobs_dir, f.pod, job_limits, &jobs);
      !s.ok())
    return Usage("--jobs-dir: " + s.message());
  hairsim::HairSimulationService service(&sessions, pool.get(), service_limits, tenants.get(),
                                         store.get(), &metrics, jobs.get());
  service.SetReady(false);

  int port = 0;
  std::unique_ptr<grpc::Server> server = StartServer(
      f, service_limits, &service, tenants.get(), &port,
      std::make_unique<hairsim::CallObserverFactory>(
          f.log_format == "json" ? hairsim::LogFormat::kJson : hairsim::LogFormat::kText,
          &std::cerr, &metrics, tenants.get()));
  if (!server || port == 0) {
    std::cerr << "hairsimd: cannot listen on " << f.listen << "\n";
    return 1;
  }
  // Listening before the sessions and jobs come back (each groom file or
  // head mesh takes seconds to import again), so that probes are answered
  // meanwhile: health NOT_SERVING and every other call UNAVAILABLE until
  // they are.
  server->GetHealthCheckService()->SetServingStatus(false);
  std::cout << "hairsimd: pod " << f.pod << " listening on " << f.listen << " (port " << port
            << "), renderer " << (pool ? pool->description() : "none") << std::endl;
  if (!f.tls_cert.empty() && !tenants)
    std::cout << "hairsimd: warning: TLS without --auth-tokens: every caller is one tenant and "
                 "sees every session"
              << std::endl;
  if (store) RestoreSessions(f.state_dir, &sessions, store.get());
  jobs->RestoreAll(service_limits,
                   [](const std::string& line) { std::cout << "hairsimd: " << line << std::endl; });
  service.SetReady(true);
  server->GetHealthCheckService()->SetServingStatus(true);
  std::cout << "hairsimd: serving" << std::endl;
  int sessions_before = sessions.Count();
  auto housekeeping = [&] {
    if (f.idle_timeout > 0) sessions.ReapIdle(std::chrono::seconds(f.idle_timeout));
    // Sessions gone since the last pass: the allocator gives their freed
    // pages back, so that the pod's memory follows its budget.
    const int now_held = sessions.Count();
    if (now_held < sessions_before) malloc_trim(0);
    sessions_before = now_held;
    service.SaveUnsaved();
    const double now =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    if (const int n = jobs->DeleteExpired(now); n > 0)
      std::cout << "hairsimd: deleted " << n << " jobs done over " << f.keep_jobs << " s ago"
                << std::endl;
  };
  ServeUntilSignal(server.get(), &service, signals, housekeeping, tenants.get(), f.auth_tokens);
  service.SaveUnsaved();  // what the last seconds changed
  std::cout << "hairsimd: stopped" << std::endl;
  return 0;
}
