// What hairsimd tells an operator: Prometheus metrics (served on
// --metrics-listen at /metrics) and one log line per call, text or JSON,
// to stderr. Calls are seen by a gRPC server interceptor (method, session,
// tenant, status, time, peer, bytes sent); the service adds what only it
// knows (step stages, render passes, the render pool's queue), and the
// server sets the sessions and nodes of each tenant. Neither a token nor a
// payload is ever logged.
#pragma once

#include <grpcpp/support/server_interceptor.h>
#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <ostream>
#include <string>

#include "hairsim/renderer/gl_renderer.h"
#include "hairsim/sim/step.h"

namespace hairsim {

class TenantRegistry;

class Metrics {
 public:
  Metrics();
  std::shared_ptr<prometheus::Registry> registry() { return registry_; }
  // What an exposer serves: the registry, with the sessions' gauges taken
  // from `source` at each scrape. Kept here: an exposer holds it weakly.
  using SessionSource = std::function<std::map<std::string, std::pair<int, int64_t>>()>;
  std::shared_ptr<prometheus::Collectable> Scraped(SessionSource source);

  void Call(const std::string& method, const std::string& code, double seconds, double bytes_sent);
  void Step(const StepProfile& profile);
  void Render(const RenderTimings& timings, double queue_seconds);
  // Sessions and nodes of each tenant now ("" is a server without tenants).
  void SetSessions(const std::map<std::string, std::pair<int, int64_t>>& by_tenant);

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Family<prometheus::Counter>& calls_;
  prometheus::Family<prometheus::Histogram>& latency_;
  prometheus::Family<prometheus::Counter>& bytes_;
  prometheus::Family<prometheus::Histogram>& stages_;
  prometheus::Family<prometheus::Histogram>& passes_;
  prometheus::Histogram& render_queue_;
  prometheus::Family<prometheus::Gauge>& sessions_;
  prometheus::Family<prometheus::Gauge>& nodes_;
  std::shared_ptr<prometheus::Collectable> scraped_;
  std::mutex mu_;  // SetSessions: the tenants last set, to zero those gone
  std::map<std::string, std::pair<int, int64_t>> last_;
};

enum class LogFormat { kText, kJson };

// One line per call to `out` (health checks, every few seconds from each
// probe, are not logged) and the call's metrics (if `metrics`). `tenants`
// (may be null) names the tenant of a call's token.
class CallObserverFactory : public grpc::experimental::ServerInterceptorFactoryInterface {
 public:
  CallObserverFactory(LogFormat format, std::ostream* out, Metrics* metrics,
                      const TenantRegistry* tenants)
      : format_(format), out_(out), metrics_(metrics), tenants_(tenants) {}
  grpc::experimental::Interceptor* CreateServerInterceptor(
      grpc::experimental::ServerRpcInfo* info) override;

  // The line of one call (for the log and its test).
  struct Call {
    std::string method, session, tenant, code, peer;
    double ms = 0;
  };
  static std::string Line(LogFormat format, const Call& c);
  void Write(const Call& c, double bytes_sent);

 private:
  LogFormat format_;
  std::ostream* out_;
  std::mutex out_mu_;
  Metrics* metrics_;
  const TenantRegistry* tenants_;
};

}  // namespace hairsim
