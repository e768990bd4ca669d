// What a call may cost the server and when it ends: streams end on
// cancellation, deletion and shutdown, one stream a session; listing never
// waits for a step; a call's work is bounded; idempotency keys, session
// ids, echoed names and snapshot imports are bounded. Label: service.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <set>
#include <thread>

#include "hairsim/sim/snapshot.h"
#include "service_fixture.h"

namespace hairsim {
namespace {

namespace pb = ::hairsim::v1;
using test::ExpectError;
using test::ServiceTest;
using test::TestServer;
using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// A stream at 0.1 fps: after its first frame it waits 10 s for the next.
pb::StreamFramesRequest SlowStream(const std::string& name) {
  pb::StreamFramesRequest req;
  req.set_name(name);
  req.set_fps(0.1);
  req.mutable_options()->set_width(32);
  req.mutable_options()->set_height(24);
  req.mutable_options()->set_encoding(pb::JPEG);
  return req;
}

// Reads the first frame of a stream, so the server is in its wait.
void ReadFirstFrame(grpc::ClientReader<pb::StreamFramesResponse>* reader) {
  pb::StreamFramesResponse frame;
  ASSERT_TRUE(reader->Read(&frame));
  EXPECT_EQ(frame.frame(), 0);
}

// Whether a new stream on `name` is accepted now (the server let the old
// one go): its first frame arrives.
bool StreamAccepted(pb::HairSimulation::Stub* stub, const std::string& name) {
  pb::StreamFramesRequest req = SlowStream(name);
  req.set_max_frames(1);
  grpc::ClientContext ctx;
  auto reader = stub->StreamFrames(&ctx, req);
  pb::StreamFramesResponse frame;
  while (reader->Read(&frame)) {
  }
  return reader->Finish().ok();
}

TEST_F(ServiceTest, StreamFpsHasAFloor) {
  const std::string name = Create();
  for (double fps : {1e-6, 0.05, -1.0}) {
    pb::StreamFramesRequest req = SlowStream(name);
    req.set_fps(fps);
    grpc::ClientContext ctx;
    auto reader = stub()->StreamFrames(&ctx, req);
    pb::StreamFramesResponse frame;
    EXPECT_FALSE(reader->Read(&frame));
    ExpectError(reader->Finish(), grpc::StatusCode::INVALID_ARGUMENT, "fps");
  }
}

// A session runs one stream (two would run its clock twice as fast); a
// second is refused while the first lasts, and accepted once it is gone.
// Cancelling a stream in its 10 s wait lets the server go at once.
TEST_F(ServiceTest, OneStreamASessionAndACancelledWaitEndsAtOnce) {
  const std::string name = Create();
  auto ctx = std::make_unique<grpc::ClientContext>();
  auto first = stub()->StreamFrames(ctx.get(), SlowStream(name));
  ReadFirstFrame(first.get());
  {
    grpc::ClientContext ctx2;
    auto second = stub()->StreamFrames(&ctx2, SlowStream(name));
    pb::StreamFramesResponse frame;
    EXPECT_FALSE(second->Read(&frame));
    ExpectError(second->Finish(), grpc::StatusCode::FAILED_PRECONDITION, "stream");
  }
  const auto t0 = Clock::now();
  ctx->TryCancel();
  first->Finish();
  // The server's handler returns within a poll or two, not after 10 s:
  // a new stream is accepted well before the old one's next frame.
  bool accepted = false;
  while (!accepted && SecondsSince(t0) < 8.0) accepted = StreamAccepted(stub(), name);
  EXPECT_TRUE(accepted);
  EXPECT_LT(SecondsSince(t0), 8.0);
}

// Deleting a session ends its stream (NOT_FOUND), so stream + delete +
// create cannot escape the session limits.
TEST_F(ServiceTest, DeletingASessionEndsItsStream) {
  const std::string name = Create();
  grpc::ClientContext ctx;
  auto stream = stub()->StreamFrames(&ctx, SlowStream(name));
  ReadFirstFrame(stream.get());
  const auto t0 = Clock::now();
  pb::DeleteSessionRequest dr;
  dr.set_name(name);
  pb::DeleteSessionResponse dresp;
  grpc::ClientContext dctx;
  ASSERT_TRUE(stub()->DeleteSession(&dctx, dr, &dresp).ok());
  pb::StreamFramesResponse frame;
  EXPECT_FALSE(stream->Read(&frame));
  ExpectError(stream->Finish(), grpc::StatusCode::NOT_FOUND, "deleted");
  EXPECT_LT(SecondsSince(t0), 8.0);  // not at the next frame, 10 s on
}

// Shutdown ends streams at their next wait, so they do not hold up the
// server's drain.
TEST_F(ServiceTest, ShutdownEndsAWaitingStream) {
  const std::string name = Create();
  grpc::ClientContext ctx;
  auto stream = stub()->StreamFrames(&ctx, SlowStream(name));
  ReadFirstFrame(stream.get());
  const auto t0 = Clock::now();
  server_->service()->BeginShutdown();
  pb::StreamFramesResponse frame;
  EXPECT_FALSE(stream->Read(&frame));
  ExpectError(stream->Finish(), grpc::StatusCode::UNAVAILABLE, "shutting down");
  EXPECT_LT(SecondsSince(t0), 8.0);
}

// GetSession and ListSessions answer from summaries while a long step holds
// the session's lock; the summary follows the steps.
TEST_F(ServiceTest, ListingDoesNotWaitForAStep) {
  const std::string name = Create("curly-long", 200);
  std::atomic<bool> stepping_done{false};
  std::thread stepper([&] {
    EXPECT_TRUE(StepFrames(name, 300).ok());
    stepping_done = true;
  });
  // Wait until the step has started (the summary's step count moves).
  int64_t steps = 0;
  const auto t0 = Clock::now();
  while (steps == 0 && SecondsSince(t0) < 60) {
    pb::GetSessionRequest gr;
    gr.set_name(name);
    pb::GetSessionResponse gresp;
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->GetSession(&ctx, gr, &gresp).ok());
    steps = gresp.session().steps();
  }
  pb::ListSessionsRequest lr;
  pb::ListSessionsResponse lresp;
  grpc::ClientContext lctx;
  ASSERT_TRUE(stub()->ListSessions(&lctx, lr, &lresp).ok());
  const bool listed_while_stepping = !stepping_done;
  stepper.join();
  EXPECT_GT(steps, 0);
  EXPECT_TRUE(listed_while_stepping) << "the 300 steps ended before the listing";
  ASSERT_EQ(lresp.sessions_size(), 1);
  EXPECT_LT(lresp.sessions(0).steps(), 300);
}

// A call's work is steps x nodes: the same duration is fine for a small
// groom and refused, naming the duration, for a large one.
TEST_F(ServiceTest, AStepCallIsBoundedInWorkNotOnlySteps) {
  ServiceLimits limits;
  limits.max_node_steps_per_call = 200'000;
  TestServer server("pod-1", 4, nullptr, limits);
  auto create = [&](int wisps) {
    pb::CreateSessionRequest req;
    req.mutable_groom()->set_preset("straight-short");
    req.mutable_groom()->set_wisp_count(wisps);
    pb::CreateSessionResponse resp;
    grpc::ClientContext ctx;
    EXPECT_TRUE(server.stub()->CreateSession(&ctx, req, &resp).ok());
    return resp.session();
  };
  const pb::Session small = create(10), large = create(400);
  auto step = [&](const pb::Session& s) {
    pb::StepSessionRequest req;
    req.set_name(s.name());
    req.set_frames(200'000 / small.nodes());
    pb::StepSessionResponse resp;
    grpc::ClientContext ctx;
    return server.stub()->StepSession(&ctx, req, &resp);
  };
  EXPECT_TRUE(step(small).ok());
  ExpectError(step(large), grpc::StatusCode::INVALID_ARGUMENT, "duration");
}

// Idempotency keys: bounded, and a reuse with a different request is
// refused rather than answered with the first session.
TEST_F(ServiceTest, RequestIdsAreBoundedAndTiedToTheirRequest) {
  auto create = [&](const std::string& request_id, int wisps, pb::CreateSessionResponse* resp) {
    pb::CreateSessionRequest req;
    req.mutable_groom()->set_preset("straight-short");
    req.mutable_groom()->set_wisp_count(wisps);
    req.set_request_id(request_id);
    grpc::ClientContext ctx;
    return stub()->CreateSession(&ctx, req, resp);
  };
  pb::CreateSessionResponse a, b, c;
  ASSERT_TRUE(create("key-1", 10, &a).ok());
  ASSERT_TRUE(create("key-1", 10, &b).ok());
  EXPECT_EQ(a.session().name(), b.session().name());
  ExpectError(create("key-1", 12, &c), grpc::StatusCode::ALREADY_EXISTS, "request_id");
  ExpectError(create(std::string(65, 'k'), 10, &c), grpc::StatusCode::INVALID_ARGUMENT,
              "request_id");
  ExpectError(create("key 2\n", 10, &c), grpc::StatusCode::INVALID_ARGUMENT, "request_id");
}

// Session ids carry 128 bits from the OS; a name quoted back in an error is
// cut short.
TEST_F(ServiceTest, SessionIdsAreLongAndRandomAndNamesAreEchoedShort) {
  std::set<std::string> ids;
  for (int i = 0; i < 8; ++i) {
    const std::string name = Create("straight-short", 5);
    const std::string suffix = name.substr(name.find('.') + 1);
    EXPECT_EQ(suffix.size(), 32u) << name;
    EXPECT_EQ(suffix.find_first_not_of("0123456789abcdef"), std::string::npos) << name;
    ids.insert(suffix);
  }
  EXPECT_EQ(ids.size(), 8u);
  for (const std::string& bad :
       {"sessions/" + std::string(1 << 20, 'x'), std::string(1 << 20, 'y')}) {
    pb::GetSessionRequest gr;
    gr.set_name(bad);
    pb::GetSessionResponse gresp;
    grpc::ClientContext ctx;
    const grpc::Status s = stub()->GetSession(&ctx, gr, &gresp);
    EXPECT_FALSE(s.ok());
    EXPECT_LT(s.error_message().size(), 300u);
    EXPECT_NE(s.error_message().find("characters"), std::string::npos) << s.error_message();
  }
  // And the other names a request carries: a preset, a region's section, a
  // camera's view.
  const std::string long_name(1 << 20, 'z');
  pb::CreateSessionRequest cr;
  cr.mutable_groom()->set_preset(long_name);
  pb::CreateSessionResponse cresp;
  grpc::ClientContext cctx;
  const grpc::Status preset = stub()->CreateSession(&cctx, cr, &cresp);
  const std::string session = Create("straight-short", 5);
  pb::ApplySubstanceRequest ar;
  ar.set_name(session);
  ar.set_substance(pb::WATER);
  ar.set_amount(1);
  ar.mutable_region()->set_section(long_name);
  pb::ApplySubstanceResponse aresp;
  grpc::ClientContext actx;
  const grpc::Status section = stub()->ApplySubstance(&actx, ar, &aresp);
  pb::RenderFrameRequest rr;
  rr.set_name(session);
  rr.mutable_options()->mutable_camera()->set_view(long_name);
  pb::RenderFrameResponse rresp;
  grpc::ClientContext rctx;
  const grpc::Status view = stub()->RenderFrame(&rctx, rr, &rresp);
  for (const grpc::Status& s : {preset, section, view}) {
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT)
        << s.error_message().substr(0, 80);
    EXPECT_LT(s.error_message().size(), 300u);
  }
}

// An import is checked against the server's limits on the groom its header
// declares, before its model is built; and only so many run at once.
TEST_F(ServiceTest, ImportsAreCheckedBeforeBuildingAndBoundedInNumber) {
  const std::string name = Create("straight-short", 40);
  pb::ExportSnapshotRequest er;
  er.set_name(name);
  pb::ExportSnapshotResponse snap;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->ExportSnapshot(&ctx, er, &snap).ok());
  }
  SessionLimits tight;
  tight.max_total_nodes = 100;  // fewer than the snapshot's 40 wisps hold
  TestServer small("pod-2", tight, nullptr, ServiceLimits{});
  pb::ImportSnapshotRequest ir;
  ir.set_snapshot(snap.snapshot());
  pb::ImportSnapshotResponse iresp;
  {
    grpc::ClientContext ctx;
    ExpectError(small.stub()->ImportSnapshot(&ctx, ir, &iresp),
                grpc::StatusCode::RESOURCE_EXHAUSTED, "nodes");
  }
  ServiceLimits none;
  none.max_concurrent_imports = 0;
  TestServer closed("pod-3", 4, nullptr, none);
  {
    grpc::ClientContext ctx;
    ExpectError(closed.stub()->ImportSnapshot(&ctx, ir, &iresp),
                grpc::StatusCode::RESOURCE_EXHAUSTED, "imports");
  }
  ServiceLimits sized;
  sized.max_snapshot_bytes = snap.snapshot().size() - 1;
  TestServer strict("pod-4", 4, nullptr, sized);
  {
    grpc::ClientContext ctx;
    ExpectError(strict.stub()->ImportSnapshot(&ctx, ir, &iresp),
                grpc::StatusCode::RESOURCE_EXHAUSTED, "snapshot");
  }
  // The largest legal snapshot bounds what a server accepts.
  EXPECT_GT(MaxSnapshotBytes(400000), 400000u * kStateBytesPerNode);
  // (~120 MB of state and bonds, ~18 MB for the largest head mesh.)
  EXPECT_LT(MaxSnapshotBytes(400000), 140u << 20);
  // With the largest imported groom (4M strand points) it still fits the
  // 256 MiB messages hairctl accepts.
  EXPECT_GT(MaxSnapshotBytes(400000, 4000000), MaxSnapshotBytes(400000) + 4000000u * 12);
  EXPECT_LT(MaxSnapshotBytes(400000, 4000000), 250u << 20);
}

// One memory budget covers sessions, their step scratch, their render
// buffers and frames in flight: a session or a frame that does not fit is
// refused, scratch follows the steps, and deleting gives everything back.
TEST_F(ServiceTest, OneMemoryBudgetCoversSessionsScratchAndFrames) {
  MemoryBudget budget(64 << 20);
  TestServer server("pod-5", SessionLimits{}, pool_.get(), ServiceLimits{}, &budget);
  auto create = [&](int wisps, pb::CreateSessionResponse* resp) {
    pb::CreateSessionRequest req;
    req.mutable_groom()->set_preset("figure5");
    req.mutable_groom()->set_wisp_count(wisps);
    req.mutable_groom()->set_strands_per_wisp(wisps > 1000 ? 1 : 20);
    grpc::ClientContext ctx;
    return server.stub()->CreateSession(&ctx, req, resp);
  };
  pb::CreateSessionResponse big, small;
  // 20,000 wisps of 16 nodes: ~384 MB of model and state.
  ExpectError(create(20000, &big), grpc::StatusCode::RESOURCE_EXHAUSTED, "memory");
  ASSERT_TRUE(create(484, &small).ok());
  const int64_t held = budget.used();
  EXPECT_GE(held, SessionBytes(small.session().nodes(), 2 * small.session().strands()));
  {
    pb::StepSessionRequest req;
    req.set_name(small.session().name());
    req.set_frames(3);
    pb::StepSessionResponse resp;
    grpc::ClientContext ctx;
    ASSERT_TRUE(server.stub()->StepSession(&ctx, req, &resp).ok());
  }
  EXPECT_GT(budget.used(), held + (4 << 20));  // the step's scratch (~19 MB for figure 5)
  auto render = [&](int w, int h) {
    pb::RenderFrameRequest req;
    req.set_name(small.session().name());
    req.mutable_options()->set_width(w);
    req.mutable_options()->set_height(h);
    req.mutable_options()->set_encoding(pb::JPEG);
    pb::RenderFrameResponse resp;
    grpc::ClientContext ctx;
    return server.stub()->RenderFrame(&ctx, req, &resp);
  };
  // 1024x1024 needs ~130 MB while it renders: over the whole budget.
  ExpectError(render(1024, 1024), grpc::StatusCode::RESOURCE_EXHAUSTED, "render");
  ASSERT_TRUE(render(64, 48).ok());
  pb::DeleteSessionRequest dr;
  dr.set_name(small.session().name());
  pb::DeleteSessionResponse dresp;
  grpc::ClientContext dctx;
  ASSERT_TRUE(server.stub()->DeleteSession(&dctx, dr, &dresp).ok());
  EXPECT_EQ(budget.used(), 0);
}

}  // namespace
}  // namespace hairsim
