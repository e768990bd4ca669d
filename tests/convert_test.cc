// The service boundary's conversions on their own (server/convert.h): valid
// messages convert and round-trip, every invalid field is refused with a
// message naming it, and ToGrpc maps every core status code. Label: unit.
#include "convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include "hairsim/renderer/encode.h"

namespace hairsim {
namespace {

// Expects `s` to fail with `code` and a message naming `field`.
void ExpectRefused(const Status& s, const std::string& field,
                   StatusCode code = StatusCode::kInvalidArgument) {
  EXPECT_EQ(s.code(), code) << s.message();
  EXPECT_NE(s.message().find(field), std::string::npos)
      << "'" << s.message() << "' does not name " << field;
}

void SetVec(double x, double y, double z, pb::Vec3* out) {
  out->set_x(x);
  out->set_y(y);
  out->set_z(z);
}

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(ConvertTest, ToGrpcMapsEveryStatusCodeAndKeepsTheMessage) {
  using G = grpc::StatusCode;
  const std::pair<StatusCode, G> kCodes[] = {
      {StatusCode::kOk, G::OK},
      {StatusCode::kInvalidArgument, G::INVALID_ARGUMENT},
      {StatusCode::kNotFound, G::NOT_FOUND},
      {StatusCode::kResourceExhausted, G::RESOURCE_EXHAUSTED},
      {StatusCode::kFailedPrecondition, G::FAILED_PRECONDITION},
      {StatusCode::kInternal, G::INTERNAL},
      {StatusCode::kUnavailable, G::UNAVAILABLE},
      {StatusCode::kAlreadyExists, G::ALREADY_EXISTS},
      {StatusCode::kDeadlineExceeded, G::DEADLINE_EXCEEDED},
      {StatusCode::kCancelled, G::CANCELLED},
  };
  static_assert(std::size(kCodes) == static_cast<size_t>(StatusCode::kCancelled) + 1,
                "a StatusCode without a test");
  for (const auto& [core, grpc_code] : kCodes) {
    const grpc::Status g = ToGrpc(Status(core, "field: why"));
    EXPECT_EQ(g.error_code(), grpc_code) << static_cast<int>(core);
    if (core != StatusCode::kOk) {
      EXPECT_EQ(g.error_message(), "field: why");
    }
  }
  EXPECT_TRUE(ToGrpc(Status::Ok()).ok());
}

TEST(ConvertTest, GroomRoundTripsAndDefaultsToFigure5) {
  pb::Groom in;
  in.set_preset("curly-short");
  in.set_wisp_count(40);
  in.set_strands_per_wisp(6);
  in.set_nodes_per_skeleton(12);
  in.set_length(0.2);
  SetVec(0.3, 0.2, 0.1, in.mutable_color());
  GroomDef g;
  ASSERT_TRUE(GroomFromProto(in, 7, &g).ok());
  EXPECT_EQ(g.wisp_count, 40);
  EXPECT_EQ(g.strands_per_wisp, 6);
  EXPECT_EQ(g.nodes_per_skeleton, 12);
  EXPECT_EQ(g.length, 0.2);
  EXPECT_EQ(g.color, Vec3(0.3, 0.2, 0.1));
  pb::Groom out;
  GroomToProto(g, PresetFromProto(in), &out);
  GroomDef again;
  ASSERT_TRUE(GroomFromProto(out, 7, &again).ok());
  pb::Groom out2;
  GroomToProto(again, PresetFromProto(out), &out2);
  EXPECT_EQ(out.SerializeAsString(), out2.SerializeAsString());
  EXPECT_EQ(out.preset(), "curly-short");

  EXPECT_EQ(PresetFromProto(pb::Groom()), "figure5");
  GroomDef unset, figure5;
  ASSERT_TRUE(GroomFromProto(pb::Groom(), 1, &unset).ok());
  ASSERT_TRUE(GroomPreset("figure5", 1, &figure5).ok());
  EXPECT_EQ(unset.wisp_count, figure5.wisp_count);
}

TEST(ConvertTest, GroomRefusesEachBadFieldByName) {
  auto refuse = [](const std::function<void(pb::Groom*)>& edit, const std::string& field) {
    pb::Groom in;
    in.set_preset("curly-short");
    edit(&in);
    GroomDef g;
    ExpectRefused(GroomFromProto(in, 1, &g), field);
  };
  refuse([](pb::Groom* g) { g->set_preset("beehive"); }, "groom.preset");
  refuse([](pb::Groom* g) { g->set_wisp_count(-3); }, "groom.wisp_count");
  refuse([](pb::Groom* g) { g->set_strands_per_wisp(0); }, "groom.strands_per_wisp");
  refuse([](pb::Groom* g) { g->set_nodes_per_skeleton(2); }, "groom.nodes_per_skeleton");
  refuse([](pb::Groom* g) { g->set_length(kNan); }, "groom.length");
  refuse([](pb::Groom* g) { g->set_curl_radius(1.0); }, "groom.curl_radius");
  refuse([](pb::Groom* g) { g->set_curl_period(0); }, "groom.curl_period");
  refuse([](pb::Groom* g) { SetVec(2, 0, 0, g->mutable_color()); }, "groom.color");
}

// A groom file over the size a request may carry is refused before it is
// read, by its field; one that is not its format is named too.
TEST(ConvertTest, GroomFilesOverTheLimitOrBrokenAreRefusedByName) {
  pb::Groom g;
  g.mutable_file()->set_format(pb::HAIR_FILE_FORMAT_HAIR);
  g.mutable_file()->set_data(std::string(kMaxGroomFileBytes + 1, '\0'));
  GroomDef out;
  Status s = GroomFromProto(g, 1, &out);
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted);
  EXPECT_NE(s.message().find("groom.file.data"), std::string::npos) << s.message();
  g.mutable_file()->set_data("HAIR but not really");
  s = GroomFromProto(g, 1, &out);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("groom.file.data: hair file"), std::string::npos) << s.message();
  EXPECT_EQ(PresetFromProto(g), "file");
}

TEST(ConvertTest, EnvironmentRoundTripsAndMergesOnlySetFields) {
  Environment e = DefaultEnvironment();
  e.humidity = 0.8;
  e.temperature = 31;
  e.wind.speed = 4;
  e.wind.direction = Vec3(0, 0, 1);
  e.dryer.on = true;
  e.dryer.speed = 12;
  pb::Environment out;
  EnvironmentToProto(e, &out);
  Environment back;
  ASSERT_TRUE(EnvironmentFromProto(out, &back).ok());
  pb::Environment again;
  EnvironmentToProto(back, &again);
  EXPECT_EQ(out.SerializeAsString(), again.SerializeAsString());

  // Unset fields keep their values.
  pb::Environment wind_only;
  wind_only.mutable_wind()->set_speed(7);
  Environment merged = e;
  ASSERT_TRUE(MergeEnvironment(wind_only, &merged).ok());
  EXPECT_EQ(merged.wind.speed, 7);
  EXPECT_EQ(merged.humidity, 0.8);
  EXPECT_EQ(merged.dryer.speed, 12);
  // A new session's environment starts from the defaults.
  Environment fresh;
  ASSERT_TRUE(EnvironmentFromProto(wind_only, &fresh).ok());
  EXPECT_EQ(fresh.humidity, DefaultEnvironment().humidity);
  EXPECT_EQ(fresh.wind.speed, 7);
}

TEST(ConvertTest, EnvironmentRefusesEachBadFieldByNameAndStaysAsItWas) {
  auto refuse = [](const std::function<void(pb::Environment*)>& edit, const std::string& field) {
    pb::Environment in;
    edit(&in);
    Environment e = DefaultEnvironment();
    e.humidity = 0.3;
    ExpectRefused(MergeEnvironment(in, &e), field);
    EXPECT_EQ(e.humidity, 0.3) << field;
  };
  refuse([](pb::Environment* e) { SetVec(0, kNan, 0, e->mutable_gravity()); },
         "environment.gravity");
  refuse([](pb::Environment* e) { e->set_humidity(2.0); }, "environment.humidity");
  refuse([](pb::Environment* e) { e->set_temperature(500); }, "environment.temperature");
  refuse([](pb::Environment* e) { e->mutable_wind()->set_speed(kInf); }, "environment.wind.speed");
  refuse([](pb::Environment* e) { SetVec(0, 0, 0, e->mutable_wind()->mutable_direction()); },
         "environment.wind.direction");
  refuse([](pb::Environment* e) { e->mutable_wind()->set_gust_amplitude(-1); },
         "environment.wind.gust_amplitude");
  refuse([](pb::Environment* e) { e->mutable_wind()->set_turbulence(100); },
         "environment.wind.turbulence");
  refuse([](pb::Environment* e) { e->mutable_dryer()->set_range(0); }, "environment.dryer.range");
  refuse([](pb::Environment* e) { e->mutable_dryer()->set_temperature(400); },
         "environment.dryer.temperature");
  // An aimed dryer needs a session to aim at: SetEnvironment passes the aim.
  refuse([](pb::Environment* e) { e->mutable_dryer()->mutable_aim()->set_x(0.5); },
         "environment.dryer.aim");
  Environment e;
  pb::Environment humid;
  humid.set_humidity(-1);
  ExpectRefused(EnvironmentFromProto(humid, &e), "environment.humidity");
}

TEST(ConvertTest, SessionCarriesItsGroomStateAndPod) {
  SessionEntry e;
  e.id = "pod-7.abc";
  e.preset = "straight-short";
  GroomDef groom;
  ASSERT_TRUE(GroomPreset("straight-short", 3, &groom).ok());
  groom.wisp_count = 10;
  ASSERT_TRUE(BuildModel(groom, MaterialDef{}, BodyDef{}, &e.model).ok());
  e.state = MakeRestState(e.model);
  for (double& f : e.state.wetness) f = 0.5;
  pb::Session s;
  SessionToProto(e, "pod-7", &s);
  EXPECT_EQ(s.mean_wetness(), 0.0);  // the state is told only once published
  e.Publish();
  SessionToProto(e, "pod-7", &s);
  EXPECT_EQ(s.name(), "sessions/pod-7.abc");
  EXPECT_EQ(s.pod(), "pod-7");
  EXPECT_EQ(s.groom().preset(), "straight-short");
  EXPECT_EQ(s.groom().wisp_count(), 10);
  EXPECT_EQ(s.seed(), 3u);
  EXPECT_EQ(s.wisps(), 10);
  EXPECT_EQ(s.strands(), 10 * e.model.nstrand);
  EXPECT_EQ(s.nodes(), e.model.NodeCount());
  EXPECT_DOUBLE_EQ(s.mean_wetness(), 0.5);
  EXPECT_EQ(s.mean_fixative(), 0.0);
}

TEST(ConvertTest, PageSizeDefaultsAndBounds) {
  int size = 0;
  ASSERT_TRUE(PageSizeFromProto(0, &size).ok());
  EXPECT_EQ(size, kDefaultPageSize);
  ASSERT_TRUE(PageSizeFromProto(kMaxPageSize, &size).ok());
  EXPECT_EQ(size, kMaxPageSize);
  ExpectRefused(PageSizeFromProto(-1, &size), "page_size");
  ExpectRefused(PageSizeFromProto(kMaxPageSize + 1, &size), "page_size");
}

TEST(ConvertTest, RegionShapesConvertAndBadOnesAreRefusedByName) {
  pb::Region in;
  Region r;
  in.mutable_all();
  EXPECT_TRUE(RegionFromProto(in, &r).ok());
  SetVec(0, 0.1, 0, in.mutable_sphere()->mutable_center());
  in.mutable_sphere()->set_radius(0.12);
  in.set_falloff(0.02);
  ASSERT_TRUE(RegionFromProto(in, &r).ok());
  EXPECT_EQ(r.falloff, 0.02);
  in.set_section("crown");
  EXPECT_TRUE(RegionFromProto(in, &r).ok());
  in.mutable_wisps()->add_ids(3);
  EXPECT_TRUE(RegionFromProto(in, &r).ok());
  in.set_section("chin");
  ExpectRefused(RegionFromProto(in, &r), "region.section");
  ExpectRefused(RegionFromProto(pb::Region(), &r), "region");
}

TEST(ConvertTest, ApplyResultCarriesItsCounts) {
  ApplyResult r;
  r.nodes_touched = 12;
  r.bonds_formed = 3;
  pb::ApplySubstanceResponse out;
  ApplyResultToProto(r, 9, &out);
  EXPECT_EQ(out.nodes_touched(), 12);
  EXPECT_EQ(out.bonds_formed(), 3);
  EXPECT_EQ(out.bonds(), 9);
}

TEST(ConvertTest, HeadPoseConvertsAndRefusesEachBadFieldByName) {
  pb::SetHeadPoseRequest in;
  SetVec(0, 0.05, 0.01, in.mutable_position());
  SetVec(0, 2, 0, in.mutable_rotation_axis());  // normalised
  in.set_rotation_angle(0.3);
  HeadPose pose;
  ASSERT_TRUE(HeadPoseFromProto(in, &pose).ok());
  EXPECT_EQ(pose.position, Vec3(0, 0.05, 0.01));
  EXPECT_TRUE(pose.rotation.isApprox(Quat(Eigen::AngleAxisd(0.3, Vec3::UnitY()))));
  pb::SetHeadPoseRequest still;  // zero axis, zero angle: no rotation
  ASSERT_TRUE(HeadPoseFromProto(still, &pose).ok());
  EXPECT_EQ(pose.rotation.coeffs(), Quat::Identity().coeffs());

  auto refuse = [&](const std::function<void(pb::SetHeadPoseRequest*)>& edit,
                    const std::string& field) {
    pb::SetHeadPoseRequest r = in;
    edit(&r);
    ExpectRefused(HeadPoseFromProto(r, &pose), field);
  };
  refuse([](auto* r) { r->mutable_position()->set_x(kNan); }, "position");
  refuse([](auto* r) { r->mutable_position()->set_y(3); }, "position");
  refuse([](auto* r) { r->mutable_rotation_axis()->set_z(kInf); }, "rotation_axis");
  refuse([](auto* r) { r->set_rotation_angle(kNan); }, "rotation_angle");
  refuse([](auto* r) { r->clear_rotation_axis(); }, "rotation_axis");
}

TEST(ConvertTest, StepOptionsDefaultTheStepAndCarryThePairLimit) {
  StepOptions o;
  ASSERT_TRUE(StepOptionsFromProto(0, 123, &o).ok());
  EXPECT_EQ(o.dt, kDefaultDt);
  EXPECT_EQ(o.dt, 1.0 / 30.0);
  EXPECT_EQ(o.max_hair_pairs, 123u);
  ASSERT_TRUE(StepOptionsFromProto(0.01, 5, &o).ok());
  EXPECT_EQ(o.dt, 0.01);
  ExpectRefused(StepOptionsFromProto(-0.01, 5, &o), "dt");
  ExpectRefused(StepOptionsFromProto(kNan, 5, &o), "dt");
  ExpectRefused(StepOptionsFromProto(0.5, 5, &o), "dt");
}

TEST(ConvertTest, StepDurationBecomesStepsWithinTheLimits) {
  const ServiceLimits limits;
  auto steps = [&](const std::function<void(pb::StepSessionRequest*)>& edit) {
    pb::StepSessionRequest in;
    edit(&in);
    StepRequest out;
    const Status s = StepRequestFromProto(in, limits, &out);
    EXPECT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(out.options.max_hair_pairs, limits.max_hair_pairs);
    return out.steps;
  };
  EXPECT_EQ(steps([](auto* r) { r->set_frames(6); }), 6);
  EXPECT_EQ(steps([](auto* r) { r->set_frames(6), r->set_dt(1.0 / 60); }), 12);
  EXPECT_EQ(steps([](auto* r) { r->set_frames(1), r->set_dt(0.1); }), 1);  // at least one
  EXPECT_EQ(steps([](auto* r) { r->set_seconds(0.5); }), 15);
  EXPECT_EQ(steps([](auto* r) { r->set_seconds(0.01); }), 1);

  auto refuse = [&](const std::function<void(pb::StepSessionRequest*)>& edit,
                    const std::string& field) {
    pb::StepSessionRequest in;
    edit(&in);
    StepRequest out;
    ExpectRefused(StepRequestFromProto(in, limits, &out), field);
  };
  refuse([](auto* r) { r->set_frames(0); }, "frames");
  refuse([&](auto* r) { r->set_frames(limits.max_frames_per_call + 1); }, "frames");
  refuse([](auto* r) { r->set_seconds(kNan); }, "seconds");
  refuse([](auto* r) { r->set_seconds(0); }, "seconds");
  refuse([&](auto* r) { r->set_seconds(limits.max_seconds_per_call * 2); }, "seconds");
  refuse([](auto*) {}, "duration");
  refuse([](auto* r) { r->set_frames(1), r->set_dt(-1); }, "dt");
  // More steps than a call may take (one over an int, 1e-300).
  for (double dt : {1e-9, 1e-300}) {
    refuse([&](auto* r) { r->set_frames(3000), r->set_dt(dt); }, "dt");
    refuse([&](auto* r) { r->set_seconds(2), r->set_dt(dt); }, "dt");
  }
}

TEST(ConvertTest, StepResultCarriesTimeStepsAndEveryStage) {
  HairState st;
  st.time = 1.5;
  st.steps = 45;
  st.bonds.resize(4);
  StepProfile total;
  for (int k = 0; k < kStageCount; ++k) total.stage_ms[k] = k + 0.5;
  total.total_ms = 99;
  total.hair_contacts = 7;
  total.body_contacts = 8;
  total.bonds_broken = 2;
  pb::StepSessionResponse out;
  StepResultToProto(st, 10, total, &out);
  EXPECT_EQ(out.simulated_time(), 1.5);
  EXPECT_EQ(out.steps(), 45u);
  EXPECT_EQ(out.steps_taken(), 10);
  ASSERT_EQ(out.profile().stages_size(), kStageCount);
  for (int k = 0; k < kStageCount; ++k) {
    EXPECT_EQ(out.profile().stages(k).stage(), StageName(static_cast<Stage>(k)));
    EXPECT_EQ(out.profile().stages(k).ms(), k + 0.5);
  }
  EXPECT_EQ(out.profile().total_ms(), 99);
  EXPECT_EQ(out.profile().hair_contacts(), 7);
  EXPECT_EQ(out.profile().body_contacts(), 8);
  EXPECT_EQ(out.profile().bonds_broken(), 2);
  EXPECT_EQ(out.profile().bonds(), 4);
}

class ConvertModelTest : public ::testing::Test {
 protected:
  void SetUp() override {
    GroomDef groom;
    ASSERT_TRUE(GroomPreset("curly-short", 1, &groom).ok());
    groom.wisp_count = 25;
    ASSERT_TRUE(BuildModel(groom, MaterialDef{}, BodyDef{}, &model_).ok());
    state_ = MakeRestState(model_);
  }
  HairModel model_;
  HairState state_;
};

TEST_F(ConvertModelTest, WispRangeStaysInTheModelAndTheResponse) {
  const int fit_nodes = 10 * model_.nnode;  // ten wisps fit a response
  auto range = [&](int start, int count) {
    pb::GetNodeStatesRequest in;
    in.set_wisp_start(start);
    in.set_wisp_count(count);
    WispRange r;
    const Status s = WispRangeFromProto(in, model_, fit_nodes, &r);
    EXPECT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(r.start, start);
    return r.count;
  };
  EXPECT_EQ(range(0, 4), 4);
  EXPECT_EQ(range(0, 0), 10);   // as many as fit
  EXPECT_EQ(range(20, 0), 5);   // up to the last wisp
  EXPECT_EQ(range(22, 10), 3);  // clipped at the last wisp
  auto refuse = [&](int start, int count, const std::string& field, StatusCode code) {
    pb::GetNodeStatesRequest in;
    in.set_wisp_start(start);
    in.set_wisp_count(count);
    WispRange r;
    ExpectRefused(WispRangeFromProto(in, model_, fit_nodes, &r), field, code);
  };
  refuse(-1, 1, "wisp_start", StatusCode::kInvalidArgument);
  refuse(25, 1, "wisp_start", StatusCode::kInvalidArgument);
  refuse(0, -1, "wisp_count", StatusCode::kInvalidArgument);
  refuse(0, 11, "wisp_count", StatusCode::kResourceExhausted);
}

TEST_F(ConvertModelTest, NodeStatesCarryTheRangesNodesAndItsBonds) {
  Bond inside, outside;
  inside.a = model_.Node(1, 2);
  inside.b = model_.Node(20, 2);
  inside.rest_length = 0.01;
  inside.stiffness = 5;
  outside.a = model_.Node(20, 1);
  outside.b = model_.Node(21, 1);
  state_.bonds = {inside, outside};
  state_.wetness[model_.Node(1, 0)] = 0.25;
  pb::GetNodeStatesResponse out;
  NodeStatesToProto(model_, state_, WispRange{1, 3}, &out);
  const int nodes = 3 * model_.nnode;
  EXPECT_EQ(out.wisp_start(), 1);
  EXPECT_EQ(out.wisp_count(), 3);
  EXPECT_EQ(out.nodes_per_wisp(), model_.nnode);
  EXPECT_EQ(out.global_positions_size(), 3 * nodes);
  EXPECT_EQ(out.local_positions_size(), 3 * nodes);
  EXPECT_EQ(out.radius_size(), nodes);
  EXPECT_EQ(out.wetness_size(), nodes);
  EXPECT_EQ(out.fixative_size(), nodes);
  EXPECT_EQ(out.wetness(0), 0.25f);
  EXPECT_EQ(out.global_positions(1), static_cast<float>(state_.x[model_.Node(1, 0)].y()));
  ASSERT_EQ(out.bonds_size(), 1);
  EXPECT_EQ(out.bonds(0).node_a(), inside.a);
  EXPECT_EQ(out.bonds(0).node_b(), inside.b);
  EXPECT_EQ(out.bonds(0).stiffness(), 5);
  EXPECT_EQ(out.next_wisp_start(), 4);
  pb::GetNodeStatesResponse last;
  NodeStatesToProto(model_, state_, WispRange{20, 5}, &last);
  EXPECT_EQ(last.next_wisp_start(), -1);
}

TEST(ConvertTest, RenderOptionsDefaultsAndEncodings) {
  RenderRequest rr;
  ASSERT_TRUE(RenderOptionsFromProto(pb::RenderOptions(), &rr).ok());
  EXPECT_EQ(rr.scene.width, 640);
  EXPECT_EQ(rr.scene.height, 480);
  EXPECT_EQ(rr.encoding, pb::PNG);
  EXPECT_EQ(rr.quality, 1);
  pb::RenderOptions in;
  in.set_width(128);
  in.set_height(96);
  in.set_encoding(pb::JPEG);
  in.set_shadows(false);
  in.set_max_strand_stride(1);
  in.mutable_camera()->set_view("back");
  ASSERT_TRUE(RenderOptionsFromProto(in, &rr).ok());
  EXPECT_EQ(rr.scene.width, 128);
  EXPECT_EQ(rr.encoding, pb::JPEG);
  EXPECT_EQ(rr.quality, 85);
  EXPECT_FALSE(rr.scene.shadows);
  EXPECT_EQ(rr.scene.max_strand_stride, 1);
  SetVec(0, 0, 2, in.mutable_camera()->mutable_look_at()->mutable_eye());
  ASSERT_TRUE(RenderOptionsFromProto(in, &rr).ok());
  EXPECT_EQ(rr.scene.camera.eye, Vec3(0, 0, 2));
  EXPECT_EQ(rr.scene.camera.up, Vec3::UnitY());
  EXPECT_EQ(rr.scene.camera.fov_y, 0.6);
}

TEST(ConvertTest, RenderOptionsRefuseEachBadFieldByName) {
  auto refuse = [](const std::function<void(pb::RenderOptions*)>& edit, const std::string& field) {
    pb::RenderOptions in;
    edit(&in);
    RenderRequest rr;
    ExpectRefused(RenderOptionsFromProto(in, &rr), field);
  };
  refuse([](auto* o) { o->set_width(-1); }, "options.width");
  refuse([](auto* o) { o->set_width(5000); }, "options.width");
  refuse([](auto* o) { o->set_height(-4); }, "options.height");
  refuse([](auto* o) { o->mutable_camera()->set_distance(50); }, "options.camera.distance");
  refuse([](auto* o) { o->mutable_camera()->set_view("ceiling"); }, "options.camera.view");
  refuse([](auto* o) { o->mutable_camera()->mutable_look_at()->mutable_eye()->set_x(kInf); },
         "options.camera.look_at.eye");
  refuse([](auto* o) { o->mutable_camera()->mutable_look_at()->mutable_target()->set_y(kNan); },
         "options.camera.look_at.target");
  refuse([](auto* o) { o->set_encoding(pb::JPEG), o->set_quality(500); }, "options.quality");
  refuse([](auto* o) { o->set_encoding(pb::PNG), o->set_quality(10); }, "options.quality");
  refuse([](auto* o) { o->set_encoding(static_cast<pb::Encoding>(17)); }, "options.encoding");
  refuse([](auto* o) { o->set_max_strand_stride(0); }, "options.max_strand_stride");
}

TEST(ConvertTest, ImagesEncodeAsAskedAndPngRoundTrips) {
  Image image;
  image.width = 3;
  image.height = 2;
  for (int i = 0; i < 3 * 2 * 4; ++i) image.rgba.push_back(static_cast<uint8_t>(i * 10));
  RenderRequest rr;
  rr.encoding = pb::RAW_RGBA;
  pb::RenderFrameResponse out;
  ASSERT_TRUE(ImageToProto(image, rr, &out).ok());
  EXPECT_EQ(out.image(), std::string(image.rgba.begin(), image.rgba.end()));
  EXPECT_EQ(out.encoding(), pb::RAW_RGBA);
  EXPECT_EQ(out.width(), 3);
  EXPECT_EQ(out.height(), 2);
  rr.encoding = pb::PNG;
  ASSERT_TRUE(ImageToProto(image, rr, &out).ok());
  Image back;
  ASSERT_TRUE(DecodePng(out.image(), &back).ok());
  EXPECT_EQ(back.rgba, image.rgba);
  rr.encoding = pb::JPEG;
  rr.quality = 90;
  ASSERT_TRUE(ImageToProto(image, rr, &out).ok());
  EXPECT_EQ(static_cast<unsigned char>(out.image()[0]), 0xFF);
  EXPECT_EQ(out.encoding(), pb::JPEG);

  RenderTimings rt;
  rt.total_ms = 12;
  rt.strand_stride = 2;
  pb::RenderTimings timings;
  RenderTimingsToProto(3, rt, 4, &timings);
  EXPECT_EQ(timings.geometry_ms(), 3);
  EXPECT_EQ(timings.render_ms(), 12);
  EXPECT_EQ(timings.strand_stride(), 2);
  EXPECT_EQ(timings.encode_ms(), 4);
}

TEST(ConvertTest, StreamDefaultsAndRefusesEachBadFieldByName) {
  const ServiceLimits limits;
  StreamRequest sr;
  ASSERT_TRUE(StreamRequestFromProto(pb::StreamFramesRequest(), limits, &sr).ok());
  EXPECT_EQ(sr.fps, 10.0);
  EXPECT_EQ(sr.max_frames, 0);
  EXPECT_EQ(sr.step.dt, kDefaultDt);
  EXPECT_EQ(sr.catch_up, 31);  // one second at 1/30 s, and one
  auto refuse = [&](const std::function<void(pb::StreamFramesRequest*)>& edit,
                    const std::string& field) {
    pb::StreamFramesRequest in;
    edit(&in);
    ExpectRefused(StreamRequestFromProto(in, limits, &sr), field);
  };
  refuse([](auto* r) { r->set_fps(1000); }, "fps");
  refuse([](auto* r) { r->set_fps(-1); }, "fps");
  refuse([](auto* r) { r->set_max_frames(-1); }, "max_frames");
  refuse([](auto* r) { r->set_max_frames(100001); }, "max_frames");
  refuse([](auto* r) { r->set_dt(-1); }, "dt");
  refuse([](auto* r) { r->set_dt(1e-9); }, "dt");
  refuse([](auto* r) { r->mutable_options()->set_width(-1); }, "options.width");

  pb::StreamFramesResponse frame;
  frame.mutable_image()->set_simulated_time(2.5);
  StreamFrameToProto(7, 4, &frame);
  EXPECT_EQ(frame.frame(), 7);
  EXPECT_EQ(frame.steps_skipped(), 3);
  EXPECT_EQ(frame.simulated_time(), 2.5);
  StreamFrameToProto(8, 0, &frame);
  EXPECT_EQ(frame.steps_skipped(), 0);
}

}  // namespace
}  // namespace hairsim
