// The service tests' fixture: a server (sessions, renderer, service)
// reached through an in-process channel, and helpers for its calls.
#pragma once

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "service.h"

namespace hairsim::test {

namespace pb = ::hairsim::v1;

// One server (sessions, renderer, service) reachable through an in-process channel.
class TestServer {
 public:
  explicit TestServer(const std::string& pod, int max_sessions = 16, RenderPool* pool = nullptr,
                      ServiceLimits limits = {})
      : TestServer(pod, Limits(max_sessions), pool, limits) {}
  TestServer(const std::string& pod, SessionLimits session_limits, RenderPool* pool,
             ServiceLimits limits, MemoryBudget* budget = nullptr)
      : sessions_(pod, session_limits, budget), service_(&sessions_, pool, limits) {
    grpc::ServerBuilder b;
    b.RegisterService(&service_);
    server_ = b.BuildAndStart();
    stub_ = pb::HairSimulation::NewStub(server_->InProcessChannel(grpc::ChannelArguments()));
  }
  ~TestServer() { server_->Shutdown(); }
  pb::HairSimulation::Stub* stub() { return stub_.get(); }
  HairSimulationService* service() { return &service_; }
  SessionManager* sessions() { return &sessions_; }

 private:
  static SessionLimits Limits(int max_sessions) {
    SessionLimits l;
    l.max_sessions = max_sessions;
    return l;
  }
  SessionManager sessions_;
  HairSimulationService service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<pb::HairSimulation::Stub> stub_;
};

class ServiceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Status s = RenderPool::Create(2, "auto", &pool_);
    ASSERT_TRUE(s.ok()) << s.message();
  }
  static void TearDownTestSuite() { pool_.reset(); }
  void SetUp() override { server_ = std::make_unique<TestServer>("pod-0", 16, pool_.get()); }

  pb::HairSimulation::Stub* stub() { return server_->stub(); }

  std::string Create(const std::string& preset = "curly-short", int wisps = 30) {
    pb::CreateSessionRequest req;
    req.mutable_groom()->set_preset(preset);
    req.mutable_groom()->set_wisp_count(wisps);
    req.mutable_groom()->set_strands_per_wisp(6);
    req.set_seed(3);
    pb::CreateSessionResponse resp;
    grpc::ClientContext ctx;
    const grpc::Status s = stub()->CreateSession(&ctx, req, &resp);
    EXPECT_TRUE(s.ok()) << s.error_message();
    return resp.session().name();
  }
  grpc::Status StepFrames(const std::string& name, int frames,
                          pb::StepSessionResponse* resp = nullptr) {
    pb::StepSessionRequest req;
    req.set_name(name);
    req.set_frames(frames);
    pb::StepSessionResponse r;
    grpc::ClientContext ctx;
    return stub()->StepSession(&ctx, req, resp ? resp : &r);
  }
  pb::GetNodeStatesResponse Nodes(pb::HairSimulation::Stub* s, const std::string& name) {
    pb::GetNodeStatesRequest req;
    req.set_name(name);
    pb::GetNodeStatesResponse resp;
    grpc::ClientContext ctx;
    EXPECT_TRUE(s->GetNodeStates(&ctx, req, &resp).ok());
    return resp;
  }

  static inline std::unique_ptr<RenderPool> pool_;
  std::unique_ptr<TestServer> server_;
};

// A full dose of the strongest fixative on all the hair of session `name`.
inline pb::ApplySubstanceRequest FixativeEverywhere(const std::string& name) {
  pb::ApplySubstanceRequest r;
  r.set_name(name);
  r.set_substance(pb::FIXATIVE);
  r.set_amount(1);
  r.set_strength(1);
  r.mutable_region()->mutable_all();
  return r;
}

// Expects `s` to fail with `code` and a message naming `field`.
inline void ExpectError(const grpc::Status& s, grpc::StatusCode code, const std::string& field) {
  EXPECT_EQ(s.error_code(), code) << s.error_message();
  EXPECT_NE(s.error_message().find(field), std::string::npos) << s.error_message();
}

}  // namespace hairsim::test
