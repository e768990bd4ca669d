// The service through an in-process channel: every RPC and its error paths,
// concurrency, and snapshots across servers. Label: service.
#include <google/protobuf/descriptor.h>
#include <google/protobuf/message.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <thread>

#include "hairsim/renderer/encode.h"
#include "hairsim/sim/geometry.h"
#include "hairsim/sim/hair_file.h"
#include "hairsim/sim/snapshot.h"
#include "mesh_fixture.h"
#include "service_fixture.h"

namespace hairsim {
namespace {

namespace pb = ::hairsim::v1;
using test::ExpectError;
using test::FixativeEverywhere;
using test::ServiceTest;
using test::TestServer;

TEST_F(ServiceTest, CreateGetListDeleteAndIdempotentRetries) {
  pb::CreateSessionRequest req;
  req.mutable_groom()->set_preset("straight-short");
  req.mutable_groom()->set_wisp_count(10);
  req.set_session_id("salon-42");
  req.set_request_id("retry-key");
  pb::CreateSessionResponse a, b;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->CreateSession(&ctx, req, &a).ok());
  }
  EXPECT_EQ(a.session().name(), "sessions/pod-0.salon-42");
  EXPECT_EQ(a.session().wisps(), 10);
  EXPECT_EQ(a.session().pod(), "pod-0");
  {
    grpc::ClientContext ctx;  // the same request id: the same session, not a second one
    ASSERT_TRUE(stub()->CreateSession(&ctx, req, &b).ok());
  }
  EXPECT_EQ(b.session().name(), a.session().name());
  for (int i = 0; i < 4; ++i) Create();
  // Paged listing visits each session once.
  std::set<std::string> seen;
  pb::ListSessionsRequest lr;
  lr.set_page_size(2);
  do {
    pb::ListSessionsResponse resp;
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->ListSessions(&ctx, lr, &resp).ok());
    EXPECT_LE(resp.sessions_size(), 2);
    for (const auto& s : resp.sessions()) EXPECT_TRUE(seen.insert(s.name()).second);
    lr.set_page_token(resp.next_page_token());
  } while (!lr.page_token().empty());
  EXPECT_EQ(seen.size(), 5u);
  pb::DeleteSessionRequest dr;
  dr.set_name(a.session().name());
  pb::DeleteSessionResponse dresp;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->DeleteSession(&ctx, dr, &dresp).ok());
  }
  pb::GetSessionRequest gr;
  gr.set_name(a.session().name());
  pb::GetSessionResponse gresp;
  grpc::ClientContext ctx;
  ExpectError(stub()->GetSession(&ctx, gr, &gresp), grpc::StatusCode::NOT_FOUND, "name");
}

TEST_F(ServiceTest, CreateRejectsBadFieldsByName) {
  auto create = [&](const std::function<void(pb::CreateSessionRequest*)>& edit) {
    pb::CreateSessionRequest req;
    req.mutable_groom()->set_preset("curly-short");
    edit(&req);
    pb::CreateSessionResponse resp;
    grpc::ClientContext ctx;
    return stub()->CreateSession(&ctx, req, &resp);
  };
  ExpectError(create([](auto* r) { r->mutable_groom()->set_preset("beehive"); }),
              grpc::StatusCode::INVALID_ARGUMENT, "preset");
  ExpectError(create([](auto* r) { r->mutable_groom()->set_wisp_count(-3); }),
              grpc::StatusCode::INVALID_ARGUMENT, "groom.wisp_count");
  ExpectError(create([](auto* r) { r->mutable_groom()->set_length(NAN); }),
              grpc::StatusCode::INVALID_ARGUMENT, "groom.length");
  ExpectError(create([](auto* r) { r->set_session_id("Bad Id!"); }),
              grpc::StatusCode::INVALID_ARGUMENT, "session_id");
  ExpectError(create([](auto* r) {
                r->mutable_groom()->set_wisp_count(20000);
                r->mutable_groom()->set_strands_per_wisp(256);
                r->mutable_groom()->set_nodes_per_skeleton(8);
              }),
              grpc::StatusCode::RESOURCE_EXHAUSTED, "strands_per_wisp");
  ExpectError(create([](auto* r) { r->mutable_environment()->set_humidity(2.0); }),
              grpc::StatusCode::INVALID_ARGUMENT, "environment.humidity");
  ExpectError(
      create([](auto* r) { r->mutable_environment()->mutable_wind()->set_speed(INFINITY); }),
      grpc::StatusCode::INVALID_ARGUMENT, "environment.wind.speed");
}

TEST_F(ServiceTest, SessionLimitIsResourceExhaustedAndOthersKeepWorking) {
  TestServer small("pod-s", 2);
  pb::CreateSessionRequest req;
  req.mutable_groom()->set_preset("straight-short");
  req.mutable_groom()->set_wisp_count(5);
  pb::CreateSessionResponse resp;
  for (int i = 0; i < 2; ++i) {
    grpc::ClientContext ctx;
    ASSERT_TRUE(small.stub()->CreateSession(&ctx, req, &resp).ok());
  }
  grpc::ClientContext ctx;
  ExpectError(small.stub()->CreateSession(&ctx, req, &resp), grpc::StatusCode::RESOURCE_EXHAUSTED,
              "sessions");
  pb::StepSessionRequest sr;
  sr.set_name(resp.session().name());
  sr.set_frames(2);
  pb::StepSessionResponse sresp;
  grpc::ClientContext ctx2;
  EXPECT_TRUE(small.stub()->StepSession(&ctx2, sr, &sresp).ok());
}

TEST_F(ServiceTest, ApplySubstanceToRegionsAndItsErrors) {
  const std::string name = Create();
  auto apply = [&](pb::Substance sub, const std::function<void(pb::Region*)>& region, double amount,
                   pb::ApplySubstanceResponse* resp) {
    pb::ApplySubstanceRequest req;
    req.set_name(name);
    req.set_substance(sub);
    req.set_amount(amount);
    req.set_strength(0.9);
    region(req.mutable_region());
    grpc::ClientContext ctx;
    return stub()->ApplySubstance(&ctx, req, resp);
  };
  pb::ApplySubstanceResponse r;
  ASSERT_TRUE(apply(
                  pb::WATER, [](pb::Region* g) { g->set_section("crown"); }, 0.7, &r)
                  .ok());
  EXPECT_GT(r.nodes_touched(), 0);
  ASSERT_TRUE(apply(
                  pb::FIXATIVE, [](pb::Region* g) { g->mutable_all(); }, 1.0, &r)
                  .ok());
  EXPECT_GT(r.bonds(), 0);
  const auto nodes = Nodes(stub(), name);
  double wet = 0;
  for (float f : nodes.wetness()) wet += f;
  EXPECT_GT(wet, 0.0);
  EXPECT_LT(wet, 0.7 * nodes.wetness_size());  // only the crown
  ExpectError(apply(
                  pb::SUBSTANCE_UNSPECIFIED, [](pb::Region* g) { g->mutable_all(); }, 0.5, &r),
              grpc::StatusCode::INVALID_ARGUMENT, "substance");
  ExpectError(apply(
                  pb::WATER, [](pb::Region* g) { g->mutable_all(); }, 3.0, &r),
              grpc::StatusCode::INVALID_ARGUMENT, "amount");
  ExpectError(apply(
                  pb::WATER, [](pb::Region*) {}, 0.5, &r),
              grpc::StatusCode::INVALID_ARGUMENT, "region");
  ExpectError(apply(
                  pb::WATER, [](pb::Region* g) { g->mutable_sphere()->set_radius(-1); }, 0.5, &r),
              grpc::StatusCode::INVALID_ARGUMENT, "region.sphere.radius");
  ExpectError(apply(
                  pb::WATER, [](pb::Region* g) { g->mutable_wisps()->add_ids(999); }, 0.5, &r),
              grpc::StatusCode::INVALID_ARGUMENT, "region.wisps");
  ExpectError(apply(
                  pb::WATER, [](pb::Region* g) { g->set_section("chin"); }, 0.5, &r),
              grpc::StatusCode::INVALID_ARGUMENT, "region.section");
  ExpectError(
      apply(
          pb::WATER, [](pb::Region* g) { g->mutable_half_space()->mutable_point()->set_x(NAN); },
          0.5, &r),
      grpc::StatusCode::INVALID_ARGUMENT, "region.half_space");
}

// "Spray here": a brush at a point of the front view wets the hair where
// its ray meets it (every wet node within the brush of the hit), a point
// past the head touches nothing and says so, and bad brushes name the field.
TEST_F(ServiceTest, ABrushWetsTheHairWhereItsRayHits) {
  const std::string name = Create("curly-medium", 120);
  auto brush = [&](double x, double y, double radius, pb::ApplySubstanceResponse* resp) {
    pb::ApplySubstanceRequest req;
    req.set_name(name);
    req.set_substance(pb::WATER);
    req.set_amount(1);
    auto* b = req.mutable_region()->mutable_brush();
    b->mutable_camera()->set_view("front");
    b->set_x(x);
    b->set_y(y);
    b->set_radius(radius);
    grpc::ClientContext ctx;
    return stub()->ApplySubstance(&ctx, req, resp);
  };
  pb::ApplySubstanceResponse hit;
  ASSERT_TRUE(brush(0.5, 0.3, 0.04, &hit).ok());
  ASSERT_EQ(hit.brush().hit(), "hair");
  EXPECT_GT(hit.nodes_touched(), 0);
  const Vec3 at(hit.brush().point().x(), hit.brush().point().y(), hit.brush().point().z());
  const pb::GetNodeStatesResponse nodes = Nodes(stub(), name);
  int wet = 0;
  for (int n = 0; n < nodes.wetness_size(); ++n) {
    if (nodes.wetness(n) <= 0) continue;
    ++wet;
    const Vec3 p(nodes.local_positions(3 * n), nodes.local_positions(3 * n + 1),
                 nodes.local_positions(3 * n + 2));
    EXPECT_LE((p - at).norm(), 0.04 + 1e-4) << "node " << n;
  }
  EXPECT_EQ(wet, hit.nodes_touched());
  pb::ApplySubstanceResponse miss;
  ASSERT_TRUE(brush(0.01, 0.01, 0.04, &miss).ok());
  EXPECT_EQ(miss.brush().hit(), "none");
  EXPECT_EQ(miss.nodes_touched(), 0);
  ExpectError(brush(0.5, 0.3, 0.5, &miss), grpc::StatusCode::INVALID_ARGUMENT,
              "region.brush.radius");
  ExpectError(brush(1.5, 0.3, 0.04, &miss), grpc::StatusCode::INVALID_ARGUMENT, "region.brush.x");
}

// A dryer aimed from the picture: its nozzle stands off the hair the ray
// through the point meets and blows along the ray; bad aims name the field.
TEST_F(ServiceTest, ADryerAimedFromThePictureBlowsAtTheHairThere) {
  const std::string name = Create("curly-medium", 120);
  auto aim = [&](double x, double standoff, pb::SetEnvironmentResponse* resp) {
    pb::SetEnvironmentRequest req;
    req.set_name(name);
    pb::Dryer* d = req.mutable_environment()->mutable_dryer();
    d->set_on(true);
    d->mutable_aim()->mutable_camera()->set_view("front");
    d->mutable_aim()->set_x(x);
    d->mutable_aim()->set_y(0.3);
    d->mutable_aim()->set_standoff(standoff);
    grpc::ClientContext ctx;
    return stub()->SetEnvironment(&ctx, req, resp);
  };
  pb::SetEnvironmentResponse resp;
  ASSERT_TRUE(aim(0.5, 0.3, &resp).ok());
  const pb::Dryer& d = resp.environment().dryer();
  EXPECT_TRUE(d.on());
  const Vec3 origin(d.origin().x(), d.origin().y(), d.origin().z());
  const Vec3 dir(d.direction().x(), d.direction().y(), d.direction().z());
  EXPECT_NEAR(dir.norm(), 1.0, 1e-9);
  EXPECT_LT(dir.z(), -0.9);  // from the front camera, into the face
  // A brush through the same point hits hair 0.3 m (within 2 cm) ahead.
  pb::ApplySubstanceRequest brush;
  brush.set_name(name);
  brush.set_substance(pb::WATER);
  brush.set_amount(0.01);
  auto* b = brush.mutable_region()->mutable_brush();
  b->mutable_camera()->set_view("front");
  b->set_x(0.5);
  b->set_y(0.3);
  b->set_radius(0.02);
  pb::ApplySubstanceResponse hit;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->ApplySubstance(&ctx, brush, &hit).ok());
  }
  ASSERT_EQ(hit.brush().hit(), "hair");
  const Vec3 at(hit.brush().point().x(), hit.brush().point().y(), hit.brush().point().z());
  EXPECT_LT((origin + 0.3 * dir - at).norm(), 0.02 + 1e-6);
  ExpectError(aim(1.5, 0.3, &resp), grpc::StatusCode::INVALID_ARGUMENT, "environment.dryer.aim.x");
  ExpectError(aim(0.5, 2.0, &resp), grpc::StatusCode::INVALID_ARGUMENT,
              "environment.dryer.aim.standoff");
}

TEST_F(ServiceTest, EnvironmentMergesOnlySetFieldsAndHeadPoseMovesRoots) {
  const std::string name = Create();
  pb::SetEnvironmentRequest req;
  req.set_name(name);
  req.mutable_environment()->mutable_wind()->set_speed(4.0);
  pb::SetEnvironmentResponse resp;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->SetEnvironment(&ctx, req, &resp).ok());
  }
  EXPECT_EQ(resp.environment().wind().speed(), 4.0);
  EXPECT_EQ(resp.environment().humidity(), 0.5);  // untouched default
  req.mutable_environment()->set_temperature(500);
  {
    grpc::ClientContext ctx;
    ExpectError(stub()->SetEnvironment(&ctx, req, &resp), grpc::StatusCode::INVALID_ARGUMENT,
                "environment.temperature");
  }
  pb::SetHeadPoseRequest pose;
  pose.set_name(name);
  pose.mutable_position()->set_y(0.05);
  pb::SetHeadPoseResponse presp;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->SetHeadPose(&ctx, pose, &presp).ok());
  }
  const float root_y_before = Nodes(stub(), name).global_positions(1);
  ASSERT_TRUE(StepFrames(name, 1).ok());
  EXPECT_NEAR(Nodes(stub(), name).global_positions(1) - root_y_before, 0.05, 1e-5);
  pose.mutable_rotation_axis()->set_x(NAN);
  grpc::ClientContext ctx;
  ExpectError(stub()->SetHeadPose(&ctx, pose, &presp), grpc::StatusCode::INVALID_ARGUMENT,
              "rotation_axis");
}

TEST_F(ServiceTest, StepReportsTimeAndProfileAndValidatesItsDuration) {
  const std::string name = Create();
  pb::StepSessionResponse resp;
  ASSERT_TRUE(StepFrames(name, 6, &resp).ok());
  EXPECT_NEAR(resp.simulated_time(), 0.2, 1e-9);
  EXPECT_EQ(resp.steps_taken(), 6);
  EXPECT_EQ(resp.profile().stages_size(), kStageCount);
  EXPECT_EQ(resp.profile().stages(2).stage(), "solve");
  ExpectError(StepFrames(name, 0), grpc::StatusCode::INVALID_ARGUMENT, "frames");
  ExpectError(StepFrames(name, 1000000), grpc::StatusCode::INVALID_ARGUMENT, "frames");
  pb::StepSessionRequest req;
  req.set_name(name);
  req.set_seconds(0.5);
  req.set_dt(-0.01);
  {
    grpc::ClientContext ctx;
    ExpectError(stub()->StepSession(&ctx, req, &resp), grpc::StatusCode::INVALID_ARGUMENT, "dt");
  }
  req.set_dt(0);
  req.set_seconds(NAN);
  {
    grpc::ClientContext ctx;
    ExpectError(stub()->StepSession(&ctx, req, &resp), grpc::StatusCode::INVALID_ARGUMENT,
                "seconds");
  }
  req.clear_duration();
  {
    grpc::ClientContext ctx;
    ExpectError(stub()->StepSession(&ctx, req, &resp), grpc::StatusCode::INVALID_ARGUMENT,
                "duration");
  }
  // A duration over a tiny dt is refused up front, not stepped for days
  // (2e9 steps; 1e11 once overflowed the int step count).
  for (double dt : {1e-9, 1e-300}) {
    for (int use_frames : {0, 1}) {
      pb::StepSessionRequest tiny;
      tiny.set_name(name);
      tiny.set_dt(dt);
      use_frames ? tiny.set_frames(3000) : tiny.set_seconds(2);
      grpc::ClientContext ctx;
      ExpectError(stub()->StepSession(&ctx, tiny, &resp), grpc::StatusCode::INVALID_ARGUMENT, "dt");
    }
  }
  ExpectError(StepFrames("sessions/pod-0.nope", 1), grpc::StatusCode::NOT_FOUND, "name");
  ExpectError(StepFrames("nope", 1), grpc::StatusCode::INVALID_ARGUMENT, "name");
}

// Past the server's limit on touching section pairs, a step and a fixative
// fail as RESOURCE_EXHAUSTED and the session stays as it was.
TEST_F(ServiceTest, TooManyTouchingPairsAreResourceExhaustedAndTheSessionStays) {
  ServiceLimits limits;
  limits.max_hair_pairs = 50;
  TestServer small("pod-1", 4, pool_.get(), limits);
  pb::CreateSessionRequest cr;
  cr.mutable_groom()->set_preset("figure5");
  cr.mutable_groom()->set_wisp_count(100);
  cr.set_hair_interaction(pb::PAIRWISE);  // the model that counts touching pairs
  pb::CreateSessionResponse created;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(small.stub()->CreateSession(&ctx, cr, &created).ok());
  }
  const std::string name = created.session().name();
  pb::StepSessionRequest req;
  req.set_name(name);
  req.set_frames(2);
  pb::StepSessionResponse resp;
  {
    grpc::ClientContext ctx;
    const grpc::Status refused = small.stub()->StepSession(&ctx, req, &resp);
    ExpectError(refused, grpc::StatusCode::RESOURCE_EXHAUSTED, "hair_collision");
    ExpectError(refused, grpc::StatusCode::RESOURCE_EXHAUSTED,
                "or the volumetric hair interaction");
  }
  const pb::ApplySubstanceRequest ar = FixativeEverywhere(name);
  pb::ApplySubstanceResponse aresp;
  {
    grpc::ClientContext ctx;
    ExpectError(small.stub()->ApplySubstance(&ctx, ar, &aresp),
                grpc::StatusCode::RESOURCE_EXHAUSTED, "fixative");
  }
  pb::GetSessionRequest g;
  g.set_name(name);
  pb::GetSessionResponse got;
  grpc::ClientContext ctx;
  ASSERT_TRUE(small.stub()->GetSession(&ctx, g, &got).ok());
  EXPECT_EQ(got.session().simulated_time(), 0.0);
  EXPECT_EQ(got.session().steps(), 0u);
  EXPECT_EQ(got.session().bonds(), 0);
  EXPECT_EQ(got.session().mean_fixative(), 0.0);
}

// Every strand a wisp (figure 5 as 9,680 wisps of one strand, each as thin
// as one strand's share of a wisp), stepped by the volumetric model. The
// session says which model it runs; an unknown one is refused by name.
TEST_F(ServiceTest, EveryStrandAsAWispStepsUnderTheVolumetricModel) {
  auto create = [&](pb::HairInteraction interaction, pb::CreateSessionResponse* resp) {
    pb::CreateSessionRequest cr;
    cr.mutable_groom()->set_preset("figure5");
    cr.mutable_groom()->set_wisp_count(9680);
    cr.mutable_groom()->set_strands_per_wisp(1);
    cr.set_hair_interaction(interaction);
    grpc::ClientContext ctx;
    return stub()->CreateSession(&ctx, cr, resp);
  };
  pb::CreateSessionResponse volumetric, pairwise, bad;
  ASSERT_TRUE(create(pb::VOLUMETRIC, &volumetric).ok());
  EXPECT_EQ(volumetric.session().hair_interaction(), pb::VOLUMETRIC);
  // The wisp's radius follows its strands: figure 5's over sqrt(20).
  EXPECT_NEAR(volumetric.session().groom().wisp_radius(), 0.007 / std::sqrt(20.0), 1e-12);
  pb::StepSessionResponse stepped;
  ASSERT_TRUE(StepFrames(volumetric.session().name(), 1, &stepped).ok());
  EXPECT_EQ(stepped.steps_taken(), 1);
  ASSERT_TRUE(create(pb::PAIRWISE, &pairwise).ok());
  EXPECT_EQ(pairwise.session().hair_interaction(), pb::PAIRWISE);
  pb::CreateSessionResponse unspecified;
  ASSERT_TRUE(create(pb::HAIR_INTERACTION_UNSPECIFIED, &unspecified).ok());
  EXPECT_EQ(unspecified.session().hair_interaction(), pb::VOLUMETRIC);  // the service's default
  ExpectError(create(static_cast<pb::HairInteraction>(9), &bad), grpc::StatusCode::INVALID_ARGUMENT,
              "hair_interaction");
}

TEST_F(ServiceTest, StepHonoursTheDeadlineBetweenSteps) {
  const std::string name = Create("figure5", 484);
  pb::StepSessionRequest req;
  req.set_name(name);
  req.set_frames(3000);  // far more than 200 ms allows
  pb::StepSessionResponse resp;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(200));
  const auto t0 = std::chrono::steady_clock::now();
  const grpc::Status s = stub()->StepSession(&ctx, req, &resp);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  // The session is still there and usable.
  EXPECT_TRUE(StepFrames(name, 1).ok());
}

TEST_F(ServiceTest, RenderFrameEncodesAndValidates) {
  const std::string name = Create();
  pb::RenderFrameRequest req;
  req.set_name(name);
  req.mutable_options()->set_width(128);
  req.mutable_options()->set_height(96);
  req.mutable_options()->mutable_camera()->set_view("back");
  pb::RenderFrameResponse resp;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->RenderFrame(&ctx, req, &resp).ok());
  }
  Image img;
  ASSERT_TRUE(DecodePng(resp.image(), &img).ok());
  EXPECT_EQ(img.width, 128);
  EXPECT_EQ(img.height, 96);
  req.mutable_options()->set_encoding(pb::JPEG);
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->RenderFrame(&ctx, req, &resp).ok());
    EXPECT_EQ(static_cast<unsigned char>(resp.image()[0]), 0xFF);
  }
  req.mutable_options()->set_encoding(pb::RAW_RGBA);
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->RenderFrame(&ctx, req, &resp).ok());
    EXPECT_EQ(resp.image().size(), 128u * 96u * 4u);
  }
  auto bad = [&](const std::function<void(pb::RenderOptions*)>& edit, const std::string& field) {
    pb::RenderFrameRequest r = req;
    edit(r.mutable_options());
    grpc::ClientContext ctx;
    ExpectError(stub()->RenderFrame(&ctx, r, &resp), grpc::StatusCode::INVALID_ARGUMENT, field);
  };
  bad([](auto* o) { o->set_width(5000); }, "width");
  bad([](auto* o) { o->set_height(-4); }, "height");
  bad([](auto* o) { o->mutable_camera()->set_view("ceiling"); }, "camera.view");
  bad([](auto* o) { o->mutable_camera()->mutable_look_at()->mutable_eye()->set_x(INFINITY); },
      "camera.look_at.eye");
  bad([](auto* o) { o->set_encoding(pb::JPEG), o->set_quality(500); }, "quality");
  bad([](auto* o) { o->set_encoding(static_cast<pb::Encoding>(17)); }, "encoding");
  bad([](auto* o) { o->set_max_strand_stride(0); }, "max_strand_stride");
}

TEST_F(ServiceTest, NodeStatesPageThroughTheGroom) {
  const std::string name = Create("curly-short", 25);
  pb::GetNodeStatesRequest req;
  req.set_name(name);
  req.set_wisp_count(10);
  int wisps = 0;
  for (;;) {
    pb::GetNodeStatesResponse resp;
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->GetNodeStates(&ctx, req, &resp).ok());
    const int nodes = resp.wisp_count() * resp.nodes_per_wisp();
    EXPECT_EQ(resp.global_positions_size(), 3 * nodes);
    EXPECT_EQ(resp.local_positions_size(), 3 * nodes);
    EXPECT_EQ(resp.radius_size(), nodes);
    wisps += resp.wisp_count();
    if (resp.next_wisp_start() < 0) break;
    req.set_wisp_start(resp.next_wisp_start());
  }
  EXPECT_EQ(wisps, 25);
  pb::GetNodeStatesResponse resp;
  req.set_wisp_start(25);
  {
    grpc::ClientContext ctx;
    ExpectError(stub()->GetNodeStates(&ctx, req, &resp), grpc::StatusCode::INVALID_ARGUMENT,
                "wisp_start");
  }
  req.set_wisp_start(0);
  req.set_wisp_count(1 << 30);
  grpc::ClientContext ctx;
  ExpectError(stub()->GetNodeStates(&ctx, req, &resp), grpc::StatusCode::RESOURCE_EXHAUSTED,
              "wisp_count");
}

// A session's hair as a hair file: after no step, the rendered strands read
// back are the renderer's own (within float precision), in every format;
// the skeletons are the global nodes. Bad requests name their field.
TEST_F(ServiceTest, ExportStrandsGivesTheRenderersStrandsAsAHairFile) {
  const std::string name = Create("curly-short", 12);
  pb::GetNodeStatesRequest nr;
  nr.set_name(name);
  pb::GetNodeStatesResponse nodes;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->GetNodeStates(&ctx, nr, &nodes).ok());
  }
  // The session's own model and state, by its snapshot.
  pb::ExportSnapshotRequest sr;
  sr.set_name(name);
  pb::ExportSnapshotResponse snap;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->ExportSnapshot(&ctx, sr, &snap).ok());
  }
  HairModel m;
  HairState st;
  ASSERT_TRUE(DeserializeSnapshot(snap.snapshot(), &m, &st).ok());
  StrandGeometry drawn;
  BuildStrandGeometry(m, st, 4, nullptr, &drawn);
  for (const auto& [format, core] : {std::pair{pb::HAIR_FILE_FORMAT_HAIR, HairFileFormat::kCyHair},
                                     {pb::HAIR_FILE_FORMAT_DATA, HairFileFormat::kUscData},
                                     {pb::HAIR_FILE_FORMAT_PLY, HairFileFormat::kPly}}) {
    pb::ExportStrandsRequest req;
    req.set_name(name);
    req.set_format(format);
    pb::ExportStrandsResponse resp;
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->ExportStrands(&ctx, req, &resp).ok());
    StrandSet read;
    ASSERT_TRUE(ReadHairFile(core, resp.file(), &read).ok()) << HairFileFormatName(core);
    ASSERT_EQ(read.StrandCount(), drawn.strand_count);
    EXPECT_EQ(resp.strand_count(), drawn.strand_count);
    EXPECT_EQ(resp.point_count(), static_cast<int64_t>(read.PointCount()));
    ASSERT_EQ(read.position.size(), drawn.position.size());
    for (size_t k = 0; k < read.position.size(); ++k)
      ASSERT_NEAR(read.position[k], drawn.position[k], 1e-6f) << HairFileFormatName(core) << k;
  }
  pb::ExportStrandsRequest req;
  req.set_name(name);
  req.set_format(pb::HAIR_FILE_FORMAT_PLY);
  req.set_source(pb::STRAND_SOURCE_SKELETONS);
  pb::ExportStrandsResponse resp;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->ExportStrands(&ctx, req, &resp).ok());
  }
  StrandSet skeletons;
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kPly, resp.file(), &skeletons).ok());
  ASSERT_EQ(skeletons.position.size(), static_cast<size_t>(nodes.global_positions_size()));
  for (size_t k = 0; k < skeletons.position.size(); ++k)
    ASSERT_FLOAT_EQ(skeletons.position[k], nodes.global_positions(static_cast<int>(k)));
  auto expect = [&](const pb::ExportStrandsRequest& bad, grpc::StatusCode code,
                    const std::string& field) {
    pb::ExportStrandsResponse r;
    grpc::ClientContext ctx;
    ExpectError(stub()->ExportStrands(&ctx, bad, &r), code, field);
  };
  pb::ExportStrandsRequest bad = req;
  bad.clear_format();
  expect(bad, grpc::StatusCode::INVALID_ARGUMENT, "format");
  bad = req;
  bad.set_source(static_cast<pb::StrandSource>(9));
  expect(bad, grpc::StatusCode::INVALID_ARGUMENT, "source");
  bad = req;
  bad.set_subdivisions(9);
  expect(bad, grpc::StatusCode::INVALID_ARGUMENT, "subdivisions");
  bad = req;
  bad.set_name("sessions/nobody");
  expect(bad, grpc::StatusCode::NOT_FOUND, "name");
}

// Real hair in: a session from a hair file (a .data of helical strands
// hanging in front of the face, 12 nodes each) steps, and its rendered
// strands at rest are the file's, point for point. Bad files are named.
// A mesh head through the API: the session grows on it, steps, renders it
// (the rounded box shows where the ellipsoid would not), keeps it in its
// snapshot; a bad mesh names the field.
TEST_F(ServiceTest, ASessionOnAMeshHeadStepsRendersAndKeepsItsHead) {
  const Vec3 r(0.085, 0.105, 0.1);
  pb::CreateSessionRequest req;
  req.mutable_groom()->set_preset("straight-short");
  req.mutable_groom()->set_wisp_count(40);
  pb::HeadMesh* mesh = req.mutable_groom()->mutable_head_mesh();
  mesh->set_format(pb::MESH_FORMAT_OBJ);
  mesh->set_data(test::ToObj(test::Superellipsoid(r, 4.0, 24, 32), 100.0));  // in centimetres
  pb::CreateSessionResponse created;
  {
    grpc::ClientContext ctx;
    const grpc::Status st = stub()->CreateSession(&ctx, req, &created);
    ASSERT_TRUE(st.ok()) << st.error_message();
  }
  const std::string name = created.session().name();
  ASSERT_TRUE(StepFrames(name, 10).ok());
  // Nodes stay out of the rounded box.
  const pb::GetNodeStatesResponse nodes = Nodes(stub(), name);
  for (int n = 0; n < nodes.global_positions_size() / 3; ++n) {
    const Vec3 p(nodes.global_positions(3 * n), nodes.global_positions(3 * n + 1),
                 nodes.global_positions(3 * n + 2));
    EXPECT_GT(std::pow(std::abs(p.x() / r.x()), 4) + std::pow(std::abs(p.y() / r.y()), 4) +
                  std::pow(std::abs(p.z() / r.z()), 4),
              0.9)
        << "node " << n << " is inside the head";
  }
  // The picture draws the box: from the front (the face bare of hair) it
  // covers more than the same session's on the ellipsoid its box inscribes.
  auto coverage = [&](const std::string& session) {
    pb::RenderFrameRequest rr;
    rr.set_name(session);
    rr.mutable_options()->set_width(160);
    rr.mutable_options()->set_height(120);
    rr.mutable_options()->set_transparent(true);
    rr.mutable_options()->mutable_camera()->set_view("front");
    pb::RenderFrameResponse frame;
    grpc::ClientContext ctx;
    EXPECT_TRUE(stub()->RenderFrame(&ctx, rr, &frame).ok());
    Image img;
    EXPECT_TRUE(DecodePng(frame.image(), &img).ok());
    int covered = 0;
    for (size_t p = 3; p < img.rgba.size(); p += 4) covered += img.rgba[p] > 128;
    return covered;
  };
  pb::CreateSessionRequest plain = req;
  plain.mutable_groom()->clear_head_mesh();
  pb::CreateSessionResponse on_ellipsoid;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->CreateSession(&ctx, plain, &on_ellipsoid).ok());
  }
  ASSERT_TRUE(StepFrames(on_ellipsoid.session().name(), 10).ok());
  const int box = coverage(name), ellipsoid = coverage(on_ellipsoid.session().name());
  EXPECT_GT(box, ellipsoid + 50) << box << " vs " << ellipsoid;  // measured 3029 vs 2665
  // The snapshot keeps the mesh head: imported, it steps on as the original.
  pb::ExportSnapshotRequest er;
  er.set_name(name);
  pb::ExportSnapshotResponse snap;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->ExportSnapshot(&ctx, er, &snap).ok());
  }
  pb::ImportSnapshotRequest ir;
  ir.set_snapshot(snap.snapshot());
  pb::ImportSnapshotResponse imported;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->ImportSnapshot(&ctx, ir, &imported).ok());
  }
  ASSERT_TRUE(StepFrames(name, 5).ok());
  ASSERT_TRUE(StepFrames(imported.session().name(), 5).ok());
  const auto a = Nodes(stub(), name), b = Nodes(stub(), imported.session().name());
  ASSERT_EQ(a.global_positions_size(), b.global_positions_size());
  for (int k = 0; k < a.global_positions_size(); ++k)
    ASSERT_EQ(a.global_positions(k), b.global_positions(k)) << k;

  auto refused = [&](const pb::CreateSessionRequest& bad, const std::string& field) {
    pb::CreateSessionResponse resp;
    grpc::ClientContext ctx;
    ExpectError(stub()->CreateSession(&ctx, bad, &resp), grpc::StatusCode::INVALID_ARGUMENT, field);
  };
  pb::CreateSessionRequest bad = req;
  bad.mutable_groom()->mutable_head_mesh()->clear_format();
  refused(bad, "groom.head_mesh.format");
  bad = req;
  bad.mutable_groom()->mutable_head_mesh()->set_data("v 0 0 0\nf 1 2 3\n");
  refused(bad, "groom.head_mesh.data: head mesh: obj line 2");
}

TEST_F(ServiceTest, ASessionFromAHairFileDrawsTheFilesStrands) {
  StrandSet strands;
  for (int w = 0; w < 6; ++w)
    for (int k = 0; k < 5; ++k) {
      strands.points_per_strand.push_back(12);
      for (int i = 0; i < 12; ++i) {
        const double a = 2.0 * kPi * 0.02 * i / 0.1;
        const Vec3 p(0.04 * w + 0.003 * std::cos(1.3 * k), 0.1 - 0.02 * i,
                     0.4 + 0.003 * std::sin(1.3 * k));
        const Vec3 q = p + 0.01 * Vec3(std::cos(a), 0.0, std::sin(a));
        for (int d = 0; d < 3; ++d) strands.position.push_back(static_cast<float>(q[d]));
      }
    }
  std::string file;
  ASSERT_TRUE(WriteHairFile(HairFileFormat::kUscData, strands, &file).ok());
  pb::CreateSessionRequest req;
  pb::GroomFile* f = req.mutable_groom()->mutable_file();
  f->set_format(pb::HAIR_FILE_FORMAT_DATA);
  f->set_data(file);
  req.mutable_groom()->set_strands_per_wisp(5);
  req.mutable_groom()->set_nodes_per_skeleton(12);
  pb::CreateSessionResponse created;
  {
    grpc::ClientContext ctx;
    const grpc::Status st = stub()->CreateSession(&ctx, req, &created);
    ASSERT_TRUE(st.ok()) << st.error_message();
  }
  EXPECT_EQ(created.session().wisps(), 6);
  EXPECT_EQ(created.session().groom().preset(), "file");
  // What the import says it did: metres and +Y up guessed, no turn, and
  // the offset the file's points were moved by (no head to fit: none).
  const pb::ImportReport& report = created.session().imported();
  EXPECT_EQ(report.scale(), 1.0);
  EXPECT_TRUE(report.scale_guessed());
  EXPECT_EQ(report.up(), pb::UP_AXIS_Y);
  EXPECT_EQ(report.quarter_turns(), 0);
  EXPECT_EQ(report.strands_in_file(), 30);
  EXPECT_EQ(report.strands_kept(), 30);
  const double offset[3] = {report.offset().x(), report.offset().y(), report.offset().z()};
  pb::ExportStrandsRequest er;
  er.set_name(created.session().name());
  er.set_format(pb::HAIR_FILE_FORMAT_PLY);
  er.set_subdivisions(1);
  pb::ExportStrandsResponse exported;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->ExportStrands(&ctx, er, &exported).ok());
  }
  StrandSet back;
  ASSERT_TRUE(ReadHairFile(HairFileFormat::kPly, exported.file(), &back).ok());
  ASSERT_EQ(back.StrandCount(), 30);
  int matched = 0;
  for (int a = 0; a < 30; ++a)
    for (int b = 0; b < 30; ++b) {
      double worst = 0;
      for (int k = 0; k < 36; ++k)
        worst = std::max(worst, std::abs(double(strands.position[a * 36 + k]) + offset[k % 3] -
                                         back.position[b * 36 + k]));
      if (worst < 1e-5) {
        ++matched;
        break;
      }
    }
  EXPECT_EQ(matched, 30);
  EXPECT_TRUE(StepFrames(created.session().name(), 10).ok());

  auto refused = [&](const pb::CreateSessionRequest& bad, grpc::StatusCode code,
                     const std::string& field) {
    pb::CreateSessionResponse r;
    grpc::ClientContext ctx;
    ExpectError(stub()->CreateSession(&ctx, bad, &r), code, field);
  };
  pb::CreateSessionRequest bad = req;
  bad.mutable_groom()->mutable_file()->set_data(file.substr(0, file.size() / 2));
  refused(bad, grpc::StatusCode::INVALID_ARGUMENT, "groom.file.data");
  bad = req;
  bad.mutable_groom()->mutable_file()->clear_format();
  refused(bad, grpc::StatusCode::INVALID_ARGUMENT, "groom.file.format");
  bad = req;
  bad.mutable_groom()->mutable_file()->set_scale(-1.0);
  refused(bad, grpc::StatusCode::INVALID_ARGUMENT, "scale");

  // The same file uploaded in 100-byte chunks makes the same hair.
  auto upload = [&](const std::vector<pb::UploadGroomRequest>& messages,
                    pb::CreateSessionResponse* r) {
    grpc::ClientContext ctx;
    auto writer = stub()->UploadGroom(&ctx, r);
    for (const auto& m : messages)
      if (!writer->Write(m)) break;
    writer->WritesDone();
    return writer->Finish();
  };
  std::vector<pb::UploadGroomRequest> messages(1);
  *messages[0].mutable_session() = req;
  messages[0].mutable_session()->mutable_groom()->mutable_file()->clear_data();
  for (size_t at = 0; at < file.size(); at += 100) {
    if (at > 0) messages.emplace_back();
    messages.back().set_chunk(file.substr(at, 100));
  }
  pb::CreateSessionResponse uploaded;
  const grpc::Status up = upload(messages, &uploaded);
  ASSERT_TRUE(up.ok()) << up.error_message();
  EXPECT_EQ(uploaded.session().wisps(), 6);
  er.set_name(uploaded.session().name());
  pb::ExportStrandsResponse again;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->ExportStrands(&ctx, er, &again).ok());
  }
  EXPECT_EQ(again.file(), exported.file());
  // The request only first; a stream without it is named.
  std::vector<pb::UploadGroomRequest> late = messages;
  *late[1].mutable_session() = req;
  pb::CreateSessionResponse r;
  ExpectError(upload(late, &r), grpc::StatusCode::INVALID_ARGUMENT, "session");
  ExpectError(upload({messages[1]}, &r), grpc::StatusCode::INVALID_ARGUMENT, "session");
}

TEST_F(ServiceTest, StreamFramesDeliversFramesAndAdvancesTime) {
  const std::string name = Create();
  pb::StreamFramesRequest req;
  req.set_name(name);
  req.set_fps(20);
  req.set_max_frames(4);
  req.mutable_options()->set_width(64);
  req.mutable_options()->set_height(48);
  req.mutable_options()->set_encoding(pb::JPEG);
  grpc::ClientContext ctx;
  auto reader = stub()->StreamFrames(&ctx, req);
  pb::StreamFramesResponse frame;
  int n = 0;
  double last_time = -1;
  while (reader->Read(&frame)) {
    EXPECT_EQ(frame.frame(), n++);
    EXPECT_GE(frame.simulated_time(), last_time);
    last_time = frame.simulated_time();
    EXPECT_FALSE(frame.image().image().empty());
  }
  EXPECT_TRUE(reader->Finish().ok());
  EXPECT_EQ(n, 4);
  EXPECT_GT(last_time, 0.0);
  pb::StreamFramesRequest bad = req;
  bad.set_fps(1000);
  grpc::ClientContext ctx2;
  auto r2 = stub()->StreamFrames(&ctx2, bad);
  while (r2->Read(&frame)) {
  }
  ExpectError(r2->Finish(), grpc::StatusCode::INVALID_ARGUMENT, "fps");
  // A frame catches up to a second: 1 / dt steps, so a tiny dt is refused.
  bad = req;
  bad.set_dt(1e-9);
  grpc::ClientContext ctx3;
  auto r3 = stub()->StreamFrames(&ctx3, bad);
  while (r3->Read(&frame)) {
  }
  ExpectError(r3->Finish(), grpc::StatusCode::INVALID_ARGUMENT, "dt");
}

TEST_F(ServiceTest, ASlowStreamReaderGetsTheLatestFrameNotABacklog) {
  const std::string name = Create();
  pb::StreamFramesRequest req;
  req.set_name(name);
  req.set_fps(20);  // a frame every 50 ms of wall time...
  req.set_max_frames(5);
  // ...of ~300 KB each, more than the transport's flow-control window, so a
  // reader that does not read holds the server's next write back.
  req.mutable_options()->set_width(320);
  req.mutable_options()->set_height(240);
  req.mutable_options()->set_encoding(pb::RAW_RGBA);
  grpc::ClientContext ctx;
  auto reader = stub()->StreamFrames(&ctx, req);
  pb::StreamFramesResponse frame;
  std::vector<double> times;
  int skipped = 0;
  while (reader->Read(&frame)) {
    times.push_back(frame.simulated_time());
    skipped += frame.steps_skipped();
    std::this_thread::sleep_for(std::chrono::milliseconds(400));  // ...but the reader takes 400 ms
  }
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_EQ(times.size(), 5u);
  // The simulation followed the wall clock: the last frame shows far more
  // than the 4 x 50 ms a backlog of queued frames would.
  EXPECT_GT(times.back() - times.front(), 0.6);
  EXPECT_GT(skipped, 0);
}

TEST_F(ServiceTest, EightSessionsFromEightThreadsMatchEachRunAlone) {
  // Each thread creates, wets, steps and renders its own session.
  auto run = [&](pb::HairSimulation::Stub* s, int k, std::string* nodes_bytes, std::string* image) {
    pb::CreateSessionRequest cr;
    cr.mutable_groom()->set_preset("wavy-short");
    cr.mutable_groom()->set_wisp_count(20);
    cr.mutable_groom()->set_strands_per_wisp(4);
    cr.set_seed(100 + k);
    pb::CreateSessionResponse created;
    grpc::ClientContext c1;
    ASSERT_TRUE(s->CreateSession(&c1, cr, &created).ok());
    pb::ApplySubstanceRequest ar;
    ar.set_name(created.session().name());
    ar.set_substance(pb::WATER);
    ar.set_amount(0.1 * k);
    ar.mutable_region()->mutable_all();
    pb::ApplySubstanceResponse ap;
    grpc::ClientContext c2;
    ASSERT_TRUE(s->ApplySubstance(&c2, ar, &ap).ok());
    pb::StepSessionRequest sr;
    sr.set_name(created.session().name());
    sr.set_frames(10);
    pb::StepSessionResponse st;
    grpc::ClientContext c3;
    ASSERT_TRUE(s->StepSession(&c3, sr, &st).ok());
    pb::RenderFrameRequest rr;
    rr.set_name(created.session().name());
    rr.mutable_options()->set_width(64);
    rr.mutable_options()->set_height(48);
    rr.mutable_options()->set_encoding(pb::RAW_RGBA);
    pb::RenderFrameResponse img;
    grpc::ClientContext c4;
    ASSERT_TRUE(s->RenderFrame(&c4, rr, &img).ok());
    *image = img.image();
    auto n = Nodes(s, created.session().name());
    n.SerializeToString(nodes_bytes);
  };
  std::vector<std::string> alone_nodes(8), alone_images(8), nodes(8), images(8);
  for (int k = 0; k < 8; ++k) {
    TestServer solo("pod-0", 16, pool_.get());
    run(solo.stub(), k, &alone_nodes[k], &alone_images[k]);
  }
  std::vector<std::thread> threads;
  for (int k = 0; k < 8; ++k)
    threads.emplace_back([&, k] { run(stub(), k, &nodes[k], &images[k]); });
  for (auto& t : threads) t.join();
  for (int k = 0; k < 8; ++k) {
    EXPECT_EQ(nodes[k], alone_nodes[k]) << "session " << k;
    EXPECT_EQ(images[k], alone_images[k]) << "session " << k;
  }
}

TEST_F(ServiceTest, SnapshotImportedIntoASecondServerStepsIdentically) {
  const std::string name = Create("curly-short", 30);
  const pb::ApplySubstanceRequest ar = FixativeEverywhere(name);
  pb::ApplySubstanceResponse ap;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->ApplySubstance(&ctx, ar, &ap).ok());
  }
  ASSERT_TRUE(StepFrames(name, 5).ok());
  pb::ExportSnapshotRequest er;
  er.set_name(name);
  pb::ExportSnapshotResponse snap;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->ExportSnapshot(&ctx, er, &snap).ok());
  }
  TestServer other("pod-1");
  pb::ImportSnapshotRequest ir;
  ir.set_snapshot(snap.snapshot());
  pb::ImportSnapshotResponse imported;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(other.stub()->ImportSnapshot(&ctx, ir, &imported).ok());
  }
  EXPECT_EQ(imported.session().pod(), "pod-1");
  EXPECT_EQ(imported.session().bonds(), ap.bonds());
  pb::StepSessionRequest sr;
  sr.set_name(imported.session().name());
  sr.set_frames(10);
  pb::StepSessionResponse st;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(other.stub()->StepSession(&ctx, sr, &st).ok());
  }
  ASSERT_TRUE(StepFrames(name, 10).ok());
  std::string a, b;
  auto na = Nodes(stub(), name), nb = Nodes(other.stub(), imported.session().name());
  na.SerializeToString(&a);
  nb.SerializeToString(&b);
  EXPECT_EQ(a, b);
  ir.set_snapshot("garbage");
  grpc::ClientContext ctx;
  ExpectError(other.stub()->ImportSnapshot(&ctx, ir, &imported), grpc::StatusCode::INVALID_ARGUMENT,
              "snapshot");
}

// Random requests: every field of a request set or not at random (through
// protobuf reflection), numbers drawn from sane values, edge values (0,
// -1, the type's extremes, NaN, infinities, denormals) and a few strings
// the service knows, the session's own name most of the time. Every answer
// must be a status the API documents, with a message, within seconds, and
// the session must still step afterwards.
class RandomRequests {
 public:
  RandomRequests(uint64_t seed, std::string name, std::string snapshot)
      : rng_(seed), name_(std::move(name)), snapshot_(std::move(snapshot)) {}

  void Fill(google::protobuf::Message* m, int depth = 0) {
    using google::protobuf::FieldDescriptor;
    using R = google::protobuf::Reflection;
    const google::protobuf::Descriptor* d = m->GetDescriptor();
    const R* r = m->GetReflection();
    for (int i = 0; i < d->field_count(); ++i) {
      const FieldDescriptor* f = d->field(i);
      if (Pick(2) == 0 && f->name() != "name") continue;
      const bool rep = f->is_repeated();
      // Sets the field, or adds to it when repeated.
      auto put = [&](auto set, auto add, auto v) { rep ? (r->*add)(m, f, v) : (r->*set)(m, f, v); };
      for (int k = 0, count = rep ? Pick(4) : 1; k < count; ++k) {
        switch (f->cpp_type()) {
          case FieldDescriptor::CPPTYPE_INT32:
            put(&R::SetInt32, &R::AddInt32, static_cast<int32_t>(Int()));
            break;
          case FieldDescriptor::CPPTYPE_INT64:
            put(&R::SetInt64, &R::AddInt64, Int());
            break;
          case FieldDescriptor::CPPTYPE_UINT32:
            put(&R::SetUInt32, &R::AddUInt32, static_cast<uint32_t>(Int()));
            break;
          case FieldDescriptor::CPPTYPE_UINT64:
            put(&R::SetUInt64, &R::AddUInt64, static_cast<uint64_t>(Int()));
            break;
          case FieldDescriptor::CPPTYPE_DOUBLE:
            put(&R::SetDouble, &R::AddDouble, Real());
            break;
          case FieldDescriptor::CPPTYPE_FLOAT:
            put(&R::SetFloat, &R::AddFloat, static_cast<float>(Real()));
            break;
          case FieldDescriptor::CPPTYPE_BOOL:
            put(&R::SetBool, &R::AddBool, Pick(2) == 1);
            break;
          case FieldDescriptor::CPPTYPE_ENUM: {  // a declared value, or any number
            const auto* e = f->enum_type();
            put(&R::SetEnumValue, &R::AddEnumValue,
                Pick(4) == 0 ? Pick(1000) - 500 : e->value(Pick(e->value_count()))->number());
            break;
          }
          case FieldDescriptor::CPPTYPE_STRING:
            put(&R::SetString, &R::AddString, String(f->name()));
            break;
          case FieldDescriptor::CPPTYPE_MESSAGE:
            if (depth < 4) Fill(rep ? r->AddMessage(m, f) : r->MutableMessage(m, f), depth + 1);
            break;
        }
      }
    }
  }
  int Pick(int n) { return static_cast<int>(rng_() % static_cast<uint64_t>(n)); }

 private:
  int64_t Int() {
    static constexpr int64_t kEdge[] = {0,     1,         -1,        2,         7,
                                        100,   100000,    4097,      INT32_MAX, INT32_MIN,
                                        65536, INT64_MAX, INT64_MIN, 1000000000};
    if (Pick(2) == 0) return 1 + Pick(10);
    return kEdge[Pick(std::size(kEdge))];
  }
  double Real() {
    static const double kEdge[] = {
        0, 1, -1, 0.5, 1e-9, 1e9, -1e9, std::nan(""), INFINITY, -INFINITY, 1e-300, 5e-324, 30, 0.1};
    if (Pick(2) == 0) return std::uniform_real_distribution<double>(0, 1)(rng_);
    if (Pick(3) == 0) return std::uniform_real_distribution<double>(-3, 3)(rng_);
    return kEdge[Pick(std::size(kEdge))];
  }
  std::string String(const std::string& field) {
    static const char* kKnown[] = {"",
                                   "x",
                                   "sessions/",
                                   "sessions/../x",
                                   "front",
                                   "three-quarter",
                                   "fringe",
                                   "nape",
                                   "crown",
                                   "curly-long",
                                   "curly-short",
                                   "figure5",
                                   "straight-long",
                                   "sessions/pod-0.0",
                                   "-1",
                                   "nan"};
    if (field == "name" && Pick(10) < 7) return name_;
    if (field == "snapshot" && Pick(2) == 0 && !snapshot_.empty()) {  // damaged or cut short
      std::string s = snapshot_;
      if (Pick(2)) s[Pick(static_cast<int>(s.size()))] ^= static_cast<char>(1 << Pick(8));
      if (Pick(3) == 0) s.resize(Pick(static_cast<int>(s.size()) + 1));
      return s;
    }
    if (Pick(20) == 0) return std::string(5000, 'a');
    return kKnown[Pick(std::size(kKnown))];
  }

  std::mt19937_64 rng_;
  std::string name_, snapshot_;
};

TEST_F(ServiceTest, RandomRequestsGetDocumentedCodesAndLeaveTheSessionUsable) {
  std::string name = Create("curly-short", 20);
  auto snapshot = [&] {
    pb::ExportSnapshotRequest req;
    req.set_name(name);
    pb::ExportSnapshotResponse resp;
    grpc::ClientContext ctx;
    EXPECT_TRUE(stub()->ExportSnapshot(&ctx, req, &resp).ok());
    return resp.snapshot();
  };
  RandomRequests random(7, name, snapshot());
  int ok = 0;
  for (int call = 0; call < 1500; ++call) {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
    grpc::Status s;
    std::string what;
    auto send = [&](auto* req, auto* resp, auto method) {
      random.Fill(req);
      what = req->GetDescriptor()->name() + " " + req->ShortDebugString().substr(0, 300);
      s = (stub()->*method)(&ctx, *req, resp);
    };
#define HAIRSIM_SEND(Rpc)                              \
  {                                                    \
    pb::Rpc##Request req;                              \
    pb::Rpc##Response resp;                            \
    send(&req, &resp, &pb::HairSimulation::Stub::Rpc); \
  }
    switch (random.Pick(13)) {
      case 0:
        HAIRSIM_SEND(CreateSession) break;
      case 1:
        HAIRSIM_SEND(GetSession) break;
      case 2:
        HAIRSIM_SEND(ListSessions) break;
      case 3:
        HAIRSIM_SEND(ApplySubstance) break;
      case 4:
        HAIRSIM_SEND(SetEnvironment) break;
      case 5:
        HAIRSIM_SEND(SetHeadPose) break;
      case 6:
        HAIRSIM_SEND(StepSession) break;
      case 7:
        HAIRSIM_SEND(RenderFrame) break;
      case 8:
        HAIRSIM_SEND(GetNodeStates) break;
      case 9:
        HAIRSIM_SEND(ImportSnapshot) break;
      case 10:
        HAIRSIM_SEND(ExportSnapshot) break;
      case 11:
        HAIRSIM_SEND(ExportStrands) break;
      default:
        if (random.Pick(4) == 0) HAIRSIM_SEND(DeleteSession) else HAIRSIM_SEND(GetSession)
    }
#undef HAIRSIM_SEND
    const grpc::StatusCode c = s.error_code();
    ok += s.ok();
    const bool documented = c == grpc::OK || c == grpc::INVALID_ARGUMENT || c == grpc::NOT_FOUND ||
                            c == grpc::FAILED_PRECONDITION || c == grpc::RESOURCE_EXHAUSTED ||
                            c == grpc::ALREADY_EXISTS || c == grpc::OUT_OF_RANGE;
    ASSERT_TRUE(documented) << c << " " << s.error_message() << "\n  " << what;
    ASSERT_TRUE(s.ok() || !s.error_message().empty()) << c << "\n  " << what;
    // The session is still there and steps (or it was deleted: a new one).
    if (!StepFrames(name, 1).ok()) {
      pb::GetSessionRequest g;
      g.set_name(name);
      pb::GetSessionResponse gr;
      grpc::ClientContext gctx;
      ASSERT_EQ(stub()->GetSession(&gctx, g, &gr).error_code(), grpc::NOT_FOUND)
          << "the session exists but does not step after\n  " << what;
      name = Create("curly-short", 20);
      random = RandomRequests(call, name, snapshot());
    }
  }
  EXPECT_GT(ok, 300);  // the draws reach past validation, not only into it
}

}  // namespace
}  // namespace hairsim
