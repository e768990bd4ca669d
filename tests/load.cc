// hairsim_load: N concurrent clients of mixed calls against a server for a
// bounded time, each client creating its own sessions and working them
// (apply water and fixative, step, render, stream, node states, snapshot
// export and import, delete), then a report: calls, p50/p99 latency per
// method, and every failure by code. Exits 1 when a call failed with
// anything but a documented refusal (RESOURCE_EXHAUSTED: a limit reached).
//   hairsim_load --server ADDR [--clients 16] [--seconds 20] [--token T]
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "hairsim/status_name.h"
#include "hairsim/v1/hairsim.grpc.pb.h"

namespace pb = hairsim::v1;
using Clock = std::chrono::steady_clock;

namespace {

struct Report {
  std::mutex mu;
  std::map<std::string, std::vector<double>> ms;             // by method
  std::map<std::string, std::map<std::string, int>> failed;  // method -> code -> count
  void Add(const std::string& method, double ms_taken, const grpc::Status& s) {
    std::lock_guard<std::mutex> lock(mu);
    ms[method].push_back(ms_taken);
    if (!s.ok()) ++failed[method][hairsim::StatusCodeName(s.error_code())];
  }
};

class LoadClient {
 public:
  LoadClient(std::shared_ptr<grpc::Channel> ch, std::string token, Report* report, uint64_t seed)
      : stub_(pb::HairSimulation::NewStub(ch)),
        token_(std::move(token)),
        report_(report),
        rng_(seed) {}

  void Run(Clock::time_point until) {
    while (Clock::now() < until) {
      std::string name;
      if (!Create(&name)) continue;
      for (int k = 0; k < 12 && Clock::now() < until; ++k) Act(name);
      Delete(name);
    }
  }

 private:
  std::unique_ptr<grpc::ClientContext> Ctx() {
    auto c = std::make_unique<grpc::ClientContext>();
    c->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
    if (!token_.empty()) c->AddMetadata("authorization", "Bearer " + token_);
    return c;
  }
  template <typename Req, typename Resp, typename Fn>
  grpc::Status Call(const char* method, const Req& req, Resp* resp, Fn fn) {
    auto ctx = Ctx();
    const auto t0 = Clock::now();
    const grpc::Status s = (stub_.get()->*fn)(ctx.get(), req, resp);
    report_->Add(method, std::chrono::duration<double, std::milli>(Clock::now() - t0).count(), s);
    return s;
  }
  bool Create(std::string* name) {
    pb::CreateSessionRequest req;
    req.mutable_groom()->set_preset(rng_() % 2 ? "curly-short" : "straight-medium");
    req.mutable_groom()->set_wisp_count(20 + static_cast<int>(rng_() % 40));
    req.mutable_groom()->set_strands_per_wisp(6);
    pb::CreateSessionResponse resp;
    if (!Call("CreateSession", req, &resp, &pb::HairSimulation::Stub::CreateSession).ok())
      return false;
    *name = resp.session().name();
    return true;
  }
  void Delete(const std::string& name) {
    pb::DeleteSessionRequest req;
    req.set_name(name);
    pb::DeleteSessionResponse resp;
    Call("DeleteSession", req, &resp, &pb::HairSimulation::Stub::DeleteSession);
  }
  void Act(const std::string& name) {
    switch (rng_() % 8) {
      case 0: {
        pb::ApplySubstanceRequest req;
        req.set_name(name);
        req.set_substance(rng_() % 2 ? pb::WATER : pb::FIXATIVE);
        req.set_amount(0.5);
        req.set_strength(0.7);
        req.mutable_region()->set_section(rng_() % 2 ? "fringe" : "crown");
        pb::ApplySubstanceResponse resp;
        Call("ApplySubstance", req, &resp, &pb::HairSimulation::Stub::ApplySubstance);
        break;
      }
      case 1:
      case 2: {
        pb::StepSessionRequest req;
        req.set_name(name);
        req.set_frames(1 + static_cast<int>(rng_() % 4));
        pb::StepSessionResponse resp;
        Call("StepSession", req, &resp, &pb::HairSimulation::Stub::StepSession);
        break;
      }
      case 3: {
        pb::RenderFrameRequest req;
        req.set_name(name);
        req.mutable_options()->set_width(96);
        req.mutable_options()->set_height(72);
        req.mutable_options()->set_encoding(pb::JPEG);
        pb::RenderFrameResponse resp;
        Call("RenderFrame", req, &resp, &pb::HairSimulation::Stub::RenderFrame);
        break;
      }
      case 4: {
        pb::GetNodeStatesRequest req;
        req.set_name(name);
        req.set_wisp_count(4);
        pb::GetNodeStatesResponse resp;
        Call("GetNodeStates", req, &resp, &pb::HairSimulation::Stub::GetNodeStates);
        break;
      }
      case 5:
        Snapshot(name);
        break;
      case 6:
        Stream(name);
        break;
      default: {
        pb::ListSessionsRequest req;
        pb::ListSessionsResponse resp;
        Call("ListSessions", req, &resp, &pb::HairSimulation::Stub::ListSessions);
      }
    }
  }
  void Snapshot(const std::string& name) {
    pb::ExportSnapshotRequest req;
    req.set_name(name);
    pb::ExportSnapshotResponse snap;
    if (!Call("ExportSnapshot", req, &snap, &pb::HairSimulation::Stub::ExportSnapshot).ok()) return;
    pb::ImportSnapshotRequest ir;
    ir.set_snapshot(snap.snapshot());
    pb::ImportSnapshotResponse imported;
    if (Call("ImportSnapshot", ir, &imported, &pb::HairSimulation::Stub::ImportSnapshot).ok())
      Delete(imported.session().name());
  }
  void Stream(const std::string& name) {
    pb::StreamFramesRequest req;
    req.set_name(name);
    req.set_fps(20);
    req.set_max_frames(3);
    req.mutable_options()->set_width(48);
    req.mutable_options()->set_height(36);
    req.mutable_options()->set_encoding(pb::JPEG);
    auto ctx = Ctx();
    const auto t0 = Clock::now();
    auto reader = stub_->StreamFrames(ctx.get(), req);
    pb::StreamFramesResponse frame;
    while (reader->Read(&frame)) {
    }
    const grpc::Status s = reader->Finish();
    report_->Add("StreamFrames",
                 std::chrono::duration<double, std::milli>(Clock::now() - t0).count(), s);
  }

  std::unique_ptr<pb::HairSimulation::Stub> stub_;
  std::string token_;
  Report* report_;
  std::mt19937_64 rng_;
};

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

std::string Arg(int argc, char** argv, const std::string& name, const std::string& dflt) {
  for (int i = 1; i + 1 < argc; ++i)
    if (argv[i] == name) return argv[i + 1];
  return dflt;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string server = Arg(argc, argv, "--server", "127.0.0.1:50051");
  const int clients = std::stoi(Arg(argc, argv, "--clients", "16"));
  const int seconds = std::stoi(Arg(argc, argv, "--seconds", "20"));
  const std::string token = Arg(argc, argv, "--token", "");
  Report report;
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(256 << 20);
  const auto until = Clock::now() + std::chrono::seconds(seconds);
  std::vector<std::thread> threads;
  for (int c = 0; c < clients; ++c)
    threads.emplace_back([&, c] {
      // A channel each: clients as separate connections, as browsers are.
      auto ch = grpc::CreateCustomChannel(server, grpc::InsecureChannelCredentials(), args);
      LoadClient(ch, token, &report, 1000 + c).Run(until);
    });
  for (auto& t : threads) t.join();
  int calls = 0, undocumented = 0;
  std::printf("%-16s %7s %9s %9s  failures\n", "method", "calls", "p50 ms", "p99 ms");
  for (const auto& [method, ms] : report.ms) {
    calls += static_cast<int>(ms.size());
    std::string failures;
    for (const auto& [code, n] : report.failed[method]) {
      failures += code + " " + std::to_string(n) + " ";
      if (code != "RESOURCE_EXHAUSTED") undocumented += n;
    }
    std::printf("%-16s %7zu %9.1f %9.1f  %s\n", method.c_str(), ms.size(), Percentile(ms, 0.5),
                Percentile(ms, 0.99), failures.c_str());
  }
  std::printf("%d calls from %d clients in %d s; %d undocumented failures\n", calls, clients,
              seconds, undocumented);
  return undocumented == 0 && calls > 0 ? 0 : 1;
}
