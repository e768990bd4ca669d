#include "observer.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <grpcpp/server_context.h>

#include <chrono>
#include <cstdio>

#include "hairsim/json_string.h"
#include "hairsim/status_name.h"
#include "tenants.h"

namespace hairsim {
namespace {

using prometheus::Histogram;

// Seconds, from 1 ms to a minute.
Histogram::BucketBoundaries CallBuckets() {
  return {0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60};
}
// Seconds, from 50 us to a second (stages and passes).
Histogram::BucketBoundaries PartBuckets() {
  return {0.00005, 0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005,
          0.01,    0.025,  0.05,    0.1,    0.25,  0.5,    1};
}

// The request's `name` field (a session), if it has one; at most 128
// characters of it, so a crafted name cannot flood the log.
std::string SessionOf(const void* request) {
  const auto* m = static_cast<const google::protobuf::Message*>(request);
  const google::protobuf::FieldDescriptor* f = m->GetDescriptor()->FindFieldByName("name");
  if (f == nullptr || f->type() != google::protobuf::FieldDescriptor::TYPE_STRING ||
      f->is_repeated())
    return "";
  const std::string s = m->GetReflection()->GetString(*m, f);
  return s.substr(0, 128);
}

class CallObserver : public grpc::experimental::Interceptor {
 public:
  CallObserver(CallObserverFactory* factory, grpc::experimental::ServerRpcInfo* info,
               const TenantRegistry* tenants)
      : factory_(factory), info_(info), tenants_(tenants) {
    call_.method = info->method();
  }
  void Intercept(grpc::experimental::InterceptorBatchMethods* m) override {
    using grpc::experimental::InterceptionHookPoints;
    if (m->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_INITIAL_METADATA))
      call_.tenant = TenantOf(*m->GetRecvInitialMetadata());
    if (m->QueryInterceptionHookPoint(InterceptionHookPoints::POST_RECV_MESSAGE) &&
        m->GetRecvMessage() != nullptr)
      call_.session = SessionOf(m->GetRecvMessage());
    if (m->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_MESSAGE) &&
        m->GetSendMessage() != nullptr)
      bytes_ += static_cast<double>(
          static_cast<const google::protobuf::Message*>(m->GetSendMessage())->ByteSizeLong());
    if (m->QueryInterceptionHookPoint(InterceptionHookPoints::PRE_SEND_STATUS)) {
      call_.peer = info_->server_context()->peer();
      call_.code = StatusCodeName(m->GetSendStatus().error_code());
      call_.ms = std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
      factory_->Write(call_, bytes_);
    }
    m->Proceed();
  }

 private:
  using Clock = std::chrono::steady_clock;
  // The tenant of the call's token (never the token): "" without tenants
  // or without a valid token.
  std::string TenantOf(const std::multimap<grpc::string_ref, grpc::string_ref>& md) const {
    if (tenants_ == nullptr) return "";
    const auto it = md.find("authorization");
    if (it == md.end()) return "";
    const std::string v(it->second.data(), it->second.size());
    Tenant t;
    if (v.rfind("Bearer ", 0) != 0 || !tenants_->Authenticate(v.substr(7), &t)) return "";
    return t.name;
  }
  CallObserverFactory* factory_;
  grpc::experimental::ServerRpcInfo* info_;
  const TenantRegistry* tenants_;
  CallObserverFactory::Call call_;
  double bytes_ = 0;
  Clock::time_point start_ = Clock::now();
};

}  // namespace

namespace {

class LiveRegistry : public prometheus::Collectable {
 public:
  LiveRegistry(Metrics* metrics, Metrics::SessionSource source)
      : metrics_(metrics), source_(std::move(source)) {}
  std::vector<prometheus::MetricFamily> Collect() const override {
    if (source_) metrics_->SetSessions(source_());
    return metrics_->registry()->Collect();
  }

 private:
  Metrics* metrics_;
  Metrics::SessionSource source_;
};

}  // namespace

std::shared_ptr<prometheus::Collectable> Metrics::Scraped(SessionSource source) {
  scraped_ = std::make_shared<LiveRegistry>(this, std::move(source));
  return scraped_;
}

Metrics::Metrics()
    : registry_(std::make_shared<prometheus::Registry>()),
      calls_(prometheus::BuildCounter()
                 .Name("hairsim_calls_total")
                 .Help("Calls answered, by method and status code")
                 .Register(*registry_)),
      latency_(prometheus::BuildHistogram()
                   .Name("hairsim_call_seconds")
                   .Help("Time to answer a call, by method")
                   .Register(*registry_)),
      bytes_(prometheus::BuildCounter()
                 .Name("hairsim_sent_bytes_total")
                 .Help("Bytes of the responses sent, by method")
                 .Register(*registry_)),
      stages_(prometheus::BuildHistogram()
                  .Name("hairsim_step_stage_seconds")
                  .Help("Time of each stage of a simulation step")
                  .Register(*registry_)),
      passes_(prometheus::BuildHistogram()
                  .Name("hairsim_render_pass_seconds")
                  .Help("Time of each pass of a frame")
                  .Register(*registry_)),
      render_queue_(prometheus::BuildHistogram()
                        .Name("hairsim_render_queue_seconds")
                        .Help("Time a frame waited for a render context")
                        .Register(*registry_)
                        .Add({}, PartBuckets())),
      sessions_(prometheus::BuildGauge()
                    .Name("hairsim_sessions")
                    .Help("Sessions held, by tenant")
                    .Register(*registry_)),
      nodes_(prometheus::BuildGauge()
                 .Name("hairsim_nodes")
                 .Help("Simulation nodes of the sessions held, by tenant")
                 .Register(*registry_)) {}

void Metrics::Call(const std::string& method, const std::string& code, double seconds,
                   double bytes_sent) {
  calls_.Add({{"method", method}, {"code", code}}).Increment();
  latency_.Add({{"method", method}}, CallBuckets()).Observe(seconds);
  bytes_.Add({{"method", method}}).Increment(bytes_sent);
}

void Metrics::Step(const StepProfile& p) {
  for (int k = 0; k < kStageCount; ++k)
    stages_.Add({{"stage", StageName(static_cast<Stage>(k))}}, PartBuckets())
        .Observe(p.stage_ms[k] / 1000.0);
}

void Metrics::Render(const RenderTimings& t, double queue_seconds) {
  const std::pair<const char*, double> passes[] = {
      {"upload", t.upload_ms}, {"shadow", t.shadow_ms},       {"body", t.body_ms},
      {"hair", t.hair_ms},     {"composite", t.composite_ms}, {"readback", t.readback_ms}};
  for (const auto& [name, ms] : passes)
    passes_.Add({{"pass", name}}, PartBuckets()).Observe(ms / 1000.0);
  render_queue_.Observe(std::max(0.0, queue_seconds));
}

void Metrics::SetSessions(const std::map<std::string, std::pair<int, int64_t>>& by_tenant) {
  std::lock_guard<std::mutex> lock(mu_);
  for (const auto& [tenant, counts] : last_)
    if (!by_tenant.count(tenant)) {
      sessions_.Add({{"tenant", tenant}}).Set(0);
      nodes_.Add({{"tenant", tenant}}).Set(0);
    }
  for (const auto& [tenant, counts] : by_tenant) {
    sessions_.Add({{"tenant", tenant}}).Set(counts.first);
    nodes_.Add({{"tenant", tenant}}).Set(static_cast<double>(counts.second));
  }
  last_ = by_tenant;
}

grpc::experimental::Interceptor* CallObserverFactory::CreateServerInterceptor(
    grpc::experimental::ServerRpcInfo* info) {
  const std::string method = info->method();
  if (method.rfind("/grpc.health.", 0) == 0) return nullptr;  // the probes', every few seconds
  return new CallObserver(this, info, tenants_);
}

std::string CallObserverFactory::Line(LogFormat format, const Call& c) {
  char ms[32];
  std::snprintf(ms, sizeof ms, "%.1f", c.ms);
  if (format == LogFormat::kJson)
    return "{\"method\":" + JsonString(c.method) + ",\"session\":" + JsonString(c.session) +
           ",\"tenant\":" + JsonString(c.tenant) + ",\"code\":" + JsonString(c.code) +
           ",\"ms\":" + ms + ",\"peer\":" + JsonString(c.peer) + "}";
  // One line whatever a client put in a name: no spaces, controls or
  // newlines of its own.
  auto or_dash = [](const std::string& s) {
    if (s.empty()) return std::string("-");
    std::string out = s;
    for (char& ch : out)
      if (static_cast<unsigned char>(ch) <= ' ' || ch == 0x7f) ch = '?';
    return out;
  };
  return "call " + c.method + " session=" + or_dash(c.session) + " tenant=" + or_dash(c.tenant) +
         " code=" + c.code + " ms=" + ms + " peer=" + or_dash(c.peer);
}

void CallObserverFactory::Write(const Call& c, double bytes_sent) {
  if (metrics_ != nullptr) metrics_->Call(c.method, c.code, c.ms / 1000.0, bytes_sent);
  if (out_ == nullptr) return;
  const std::string line = Line(format_, c);
  std::lock_guard<std::mutex> lock(out_mu_);
  *out_ << line << '\n' << std::flush;
}

}  // namespace hairsim
