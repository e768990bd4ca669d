// Batch jobs through the service: a job's frames are the frames of the
// same calls made by hand, the same job gives the same bytes, cancelling
// stops it, bad specs name their field, and a kept job survives a restart.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "hairsim/renderer/encode.h"
#include "service_fixture.h"

namespace hairsim::test {
namespace {

using namespace std::chrono_literals;

// A server whose service runs jobs from a table in `dir`.
class JobServer {
 public:
  JobServer(const std::string& dir, RenderPool* pool) : sessions_("pod-j", SessionLimits{}) {
    const Status s = JobTable::Open(dir, "pod-j", {}, &jobs_);
    EXPECT_TRUE(s.ok()) << s.message();
    jobs_->RestoreAll(ServiceLimits{}, [](const std::string& line) { ADD_FAILURE() << line; });
    service_ = std::make_unique<HairSimulationService>(&sessions_, pool, ServiceLimits{}, nullptr,
                                                       nullptr, nullptr, jobs_.get());
    grpc::ServerBuilder b;
    b.RegisterService(service_.get());
    server_ = b.BuildAndStart();
    grpc::ChannelArguments args;
    args.SetMaxReceiveMessageSize(64 << 20);
    stub_ = pb::HairSimulation::NewStub(server_->InProcessChannel(args));
  }
  ~JobServer() {
    server_->Shutdown();
    service_.reset();  // its workers stop before the table goes
  }
  pb::HairSimulation::Stub* stub() { return stub_.get(); }

 private:
  std::unique_ptr<JobTable> jobs_;
  SessionManager sessions_;
  std::unique_ptr<HairSimulationService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<pb::HairSimulation::Stub> stub_;
};

class JobsTest : public ServiceTest {
 protected:
  void SetUp() override {
    ServiceTest::SetUp();
    dir_ = std::filesystem::temp_directory_path() /
           ("hairsim-jobs-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    jobs_server_ = std::make_unique<JobServer>(dir_.string(), pool_.get());
  }
  void TearDown() override {
    jobs_server_.reset();
    std::filesystem::remove_all(dir_);
  }
  pb::HairSimulation::Stub* jobs() { return jobs_server_->stub(); }

  // Curly short hair of 30 wisps x 6 strands (as ServiceTest::Create), small frames.
  static pb::JobSpec SmallShot(int frames) {
    pb::JobSpec spec;
    pb::Groom* g = spec.mutable_session()->mutable_groom();
    g->set_preset("curly-short");
    g->set_wisp_count(30);
    g->set_strands_per_wisp(6);
    spec.mutable_session()->set_seed(3);
    spec.set_frames(frames);
    spec.mutable_render()->set_width(160);
    spec.mutable_render()->set_height(120);
    spec.mutable_render()->mutable_camera()->set_view("three-quarter");
    return spec;
  }
  grpc::Status Submit(const pb::JobSpec& spec, pb::Job* job) {
    pb::CreateJobRequest req;
    *req.mutable_spec() = spec;
    grpc::ClientContext ctx;
    return jobs()->CreateJob(&ctx, req, job);
  }
  pb::Job Get(const std::string& name) {
    pb::GetJobRequest req;
    req.set_name(name);
    pb::Job job;
    grpc::ClientContext ctx;
    EXPECT_TRUE(jobs()->GetJob(&ctx, req, &job).ok());
    return job;
  }
  // Every frame of job `name`, following it to its end.
  std::vector<pb::JobFrame> Frames(const std::string& name) {
    pb::ListJobFramesRequest req;
    req.set_name(name);
    req.set_follow(true);
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + 300s);
    auto reader = jobs()->ListJobFrames(&ctx, req);
    std::vector<pb::JobFrame> out;
    for (pb::JobFrame f; reader->Read(&f);) out.push_back(f);
    const grpc::Status s = reader->Finish();
    EXPECT_TRUE(s.ok()) << s.error_message();
    return out;
  }
  pb::Job WaitDone(const std::string& name) {
    for (int i = 0; i < 3000; ++i) {
      const pb::Job j = Get(name);
      if (j.done()) return j;
      std::this_thread::sleep_for(20ms);
    }
    ADD_FAILURE() << name << " never finished";
    return Get(name);
  }

  // By hand, on the test's other server: one frame's step of `name`,
  // then its picture rendered as a job of `spec` renders it.
  void StepAndRenderAsTheJob(const std::string& name, const pb::JobSpec& spec,
                             pb::RenderFrameResponse* frame) {
    ASSERT_TRUE(StepFrames(name, 1).ok());
    pb::RenderFrameRequest rr;
    rr.set_name(name);
    *rr.mutable_options() = spec.render();
    rr.mutable_options()->set_max_strand_stride(1);  // a job's default: every strand
    grpc::ClientContext ctx;
    ASSERT_TRUE(stub()->RenderFrame(&ctx, rr, frame).ok());
  }

  std::filesystem::path dir_;
  std::unique_ptr<JobServer> jobs_server_;
};

TEST_F(JobsTest, FramesEqualTheSameCallsMadeByHand) {
  pb::JobSpec spec = SmallShot(4);
  pb::JobEvent* water = spec.add_events();
  water->set_frame(1);
  water->mutable_apply()->set_substance(pb::WATER);
  water->mutable_apply()->set_amount(0.8);
  water->mutable_apply()->mutable_region()->set_section("crown");
  pb::JobEvent* wind = spec.add_events();
  wind->set_frame(2);
  wind->mutable_environment()->mutable_wind()->set_speed(5);
  pb::Job job;
  ASSERT_TRUE(Submit(spec, &job).ok());
  EXPECT_EQ(job.state(), pb::Job::QUEUED);
  const std::vector<pb::JobFrame> frames = Frames(job.name());
  ASSERT_EQ(frames.size(), 4u);
  EXPECT_EQ(WaitDone(job.name()).state(), pb::Job::SUCCEEDED);

  // By hand, on another server: the events, a frame's step, the picture.
  const std::string name = Create();
  for (int k = 0; k < 4; ++k) {
    if (k == 1) {
      pb::ApplySubstanceRequest a = water->apply();
      a.set_name(name);
      pb::ApplySubstanceResponse r;
      grpc::ClientContext ctx;
      ASSERT_TRUE(stub()->ApplySubstance(&ctx, a, &r).ok());
    }
    if (k == 2) {
      pb::SetEnvironmentRequest e;
      e.set_name(name);
      *e.mutable_environment() = wind->environment();
      pb::SetEnvironmentResponse r;
      grpc::ClientContext ctx;
      ASSERT_TRUE(stub()->SetEnvironment(&ctx, e, &r).ok());
    }
    pb::RenderFrameResponse frame;
    ASSERT_NO_FATAL_FAILURE(StepAndRenderAsTheJob(name, spec, &frame));
    EXPECT_EQ(frames[k].frame(), k);
    EXPECT_NEAR(frames[k].simulated_time(), frame.simulated_time(), 1e-12);
    EXPECT_TRUE(frames[k].image() == frame.image()) << "frame " << k << " differs";
  }
  // And the frames differ from one another: the hair moved.
  EXPECT_FALSE(frames[0].image() == frames[3].image());
}

// A followed stream ends when the job does, not when its last frame is
// written (a moment before the job says it succeeded): hairctl batch asks
// for the job as the stream ends and must find it done. One-frame jobs
// put that moment in every stream.
TEST_F(JobsTest, AFollowedStreamEndsOnceTheJobIsDone) {
  for (int k = 0; k < 6; ++k) {
    pb::Job job;
    ASSERT_TRUE(Submit(SmallShot(1), &job).ok());
    EXPECT_EQ(Frames(job.name()).size(), 1u);
    const pb::Job after = Get(job.name());
    EXPECT_TRUE(after.done()) << k;
    EXPECT_EQ(after.state(), pb::Job::SUCCEEDED) << k;
  }
}

// The head path: each step's head target is the path's pose at the step's
// end, as SetHeadPose before each step by hand gives.
TEST_F(JobsTest, AHeadPathIsSetHeadPoseAtEveryStep) {
  pb::JobSpec spec = SmallShot(4);
  pb::HeadKey* key = spec.add_head_path();
  key->set_frame(3);
  key->mutable_position()->set_x(0.02);
  key->mutable_rotation_axis()->set_y(1);
  key->set_rotation_angle(0.6);
  pb::Job job;
  ASSERT_TRUE(Submit(spec, &job).ok());
  const auto frames = Frames(job.name());
  ASSERT_EQ(frames.size(), 4u);
  HeadPose end;
  end.position = Vec3(0.02, 0, 0);
  end.rotation = Quat(Eigen::AngleAxisd(0.6, Vec3::UnitY()));
  const std::vector<HeadKeyframe> path = {{3, end}};
  const std::string name = Create();
  for (int k = 0; k < 4; ++k) {
    const HeadPose pose = HeadAt(path, k);
    const Eigen::AngleAxisd aa(pose.rotation);
    pb::SetHeadPoseRequest hp;
    hp.set_name(name);
    hp.mutable_position()->set_x(pose.position.x());
    hp.mutable_position()->set_y(pose.position.y());
    hp.mutable_position()->set_z(pose.position.z());
    hp.mutable_rotation_axis()->set_x(aa.axis().x());
    hp.mutable_rotation_axis()->set_y(aa.axis().y());
    hp.mutable_rotation_axis()->set_z(aa.axis().z());
    hp.set_rotation_angle(aa.angle());
    pb::SetHeadPoseResponse r;
    {
      grpc::ClientContext ctx;
      ASSERT_TRUE(stub()->SetHeadPose(&ctx, hp, &r).ok());
    }
    pb::RenderFrameResponse frame;
    ASSERT_NO_FATAL_FAILURE(StepAndRenderAsTheJob(name, spec, &frame));
    // The pose goes through an angle and axis and back, bit for bit here.
    EXPECT_TRUE(frames[k].image() == frame.image()) << "frame " << k;
  }
  // And the head turned: the last frame is not the first one's head.
  EXPECT_FALSE(frames[0].image() == frames[3].image());
}

TEST_F(JobsTest, TheSameJobTwiceGivesTheSameBytesSupersampledAndTransparent) {
  pb::JobSpec spec = SmallShot(3);
  spec.mutable_render()->set_supersample(2);
  spec.mutable_render()->set_transparent(true);
  pb::CameraKey* a = spec.add_camera_path();
  a->set_frame(0);
  a->mutable_camera()->set_view("front");
  pb::CameraKey* b = spec.add_camera_path();
  b->set_frame(2);
  b->mutable_camera()->set_view("left");
  pb::Job first, second;
  ASSERT_TRUE(Submit(spec, &first).ok());
  ASSERT_TRUE(Submit(spec, &second).ok());
  const auto f1 = Frames(first.name()), f2 = Frames(second.name());
  ASSERT_EQ(f1.size(), 3u);
  ASSERT_EQ(f2.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(f1[k].image() == f2[k].image()) << "frame " << k;
  // The camera moved, and the picture is 160x120 with a transparent background.
  EXPECT_FALSE(f1[0].image() == f1[2].image());
  Image img;
  ASSERT_TRUE(DecodePng(f1[0].image(), &img).ok());
  ASSERT_EQ(img.width, 160);
  ASSERT_EQ(img.height, 120);
  EXPECT_EQ(img.rgba[3], 0) << "the top-left corner is background";
  int opaque = 0, partial = 0;
  for (size_t p = 3; p < img.rgba.size(); p += 4) {
    opaque += img.rgba[p] == 255;
    partial += img.rgba[p] > 0 && img.rgba[p] < 255;
  }
  EXPECT_GT(opaque, 500) << "the body covers its pixels";
  EXPECT_GT(partial, 100) << "edges and strands cover part of theirs";
}

TEST_F(JobsTest, CancellingStopsAJobAndKeepsItsFrames) {
  pb::Job job;
  ASSERT_TRUE(Submit(SmallShot(kMaxJobFrames), &job).ok());
  for (int i = 0; i < 3000 && Get(job.name()).frames_done() < 2; ++i)
    std::this_thread::sleep_for(10ms);
  pb::CancelJobRequest req;
  req.set_name(job.name());
  pb::Job cancelled;
  grpc::ClientContext ctx;
  ASSERT_TRUE(jobs()->CancelJob(&ctx, req, &cancelled).ok());
  const pb::Job done = WaitDone(job.name());
  EXPECT_EQ(done.state(), pb::Job::CANCELLED);
  EXPECT_EQ(done.error_code(), static_cast<int>(grpc::StatusCode::CANCELLED));
  EXPECT_GE(done.frames_done(), 2);
  EXPECT_LT(done.frames_done(), kMaxJobFrames);
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(Get(job.name()).frames_done(), done.frames_done()) << "it went on after cancelling";
  EXPECT_EQ(static_cast<int>(Frames(job.name()).size()), done.frames_done());
}

TEST_F(JobsTest, BadSpecsNameTheirField) {
  pb::Job job;
  pb::JobSpec spec = SmallShot(0);
  ExpectError(Submit(spec, &job), grpc::StatusCode::INVALID_ARGUMENT, "spec.frames");
  spec = SmallShot(3);
  spec.add_events()->set_frame(3);
  ExpectError(Submit(spec, &job), grpc::StatusCode::INVALID_ARGUMENT, "spec.events[0].frame");
  spec = SmallShot(3);
  pb::JobEvent* ev = spec.add_events();
  ev->mutable_apply()->set_substance(pb::WATER);
  ev->mutable_apply()->set_amount(2);
  ExpectError(Submit(spec, &job), grpc::StatusCode::INVALID_ARGUMENT,
              "spec.events[0].apply.amount");
  spec = SmallShot(3);
  spec.add_camera_path()->set_frame(2);
  spec.add_camera_path()->set_frame(1);
  ExpectError(Submit(spec, &job), grpc::StatusCode::INVALID_ARGUMENT, "spec.camera_path[1].frame");
  spec = SmallShot(3);
  spec.mutable_render()->set_encoding(pb::JPEG);
  spec.mutable_render()->set_transparent(true);
  ExpectError(Submit(spec, &job), grpc::StatusCode::INVALID_ARGUMENT, "spec.render.transparent");
  spec = SmallShot(3);
  spec.mutable_render()->set_width(3000);
  spec.mutable_render()->set_supersample(2);
  ExpectError(Submit(spec, &job), grpc::StatusCode::INVALID_ARGUMENT, "spec.render.supersample");
  spec = SmallShot(3);
  spec.mutable_session()->mutable_groom()->set_wisp_count(20000);
  spec.mutable_session()->mutable_groom()->set_nodes_per_skeleton(64);
  ExpectError(Submit(spec, &job), grpc::StatusCode::RESOURCE_EXHAUSTED, "groom");
  pb::GetJobRequest get;
  get.set_name("jobs/pod-j.nope");
  grpc::ClientContext ctx;
  ExpectError(jobs()->GetJob(&ctx, get, &job), grpc::StatusCode::NOT_FOUND, "name");
}

TEST_F(JobsTest, ListedUntilDeletedWithTheirFiles) {
  pb::Job job;
  ASSERT_TRUE(Submit(SmallShot(2), &job).ok());
  WaitDone(job.name());
  pb::ListJobsRequest list;
  pb::ListJobsResponse listed;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(jobs()->ListJobs(&ctx, list, &listed).ok());
  }
  ASSERT_EQ(listed.jobs_size(), 1);
  EXPECT_EQ(listed.jobs(0).name(), job.name());
  EXPECT_EQ(listed.jobs(0).frames_done(), 2);
  const std::filesystem::path files = dir_ / job.name().substr(5);
  EXPECT_TRUE(std::filesystem::exists(files / "frame-000001.png"));
  pb::DeleteJobRequest del;
  del.set_name(job.name());
  pb::DeleteJobResponse deleted;
  {
    grpc::ClientContext ctx;
    ASSERT_TRUE(jobs()->DeleteJob(&ctx, del, &deleted).ok());
  }
  EXPECT_FALSE(std::filesystem::exists(files));
  pb::GetJobRequest get;
  get.set_name(job.name());
  grpc::ClientContext ctx;
  EXPECT_EQ(jobs()->GetJob(&ctx, get, &job).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(JobsTest, AKeptJobComesBackAfterARestartWithTheSameFrames) {
  pb::Job done_job, cut_job;
  ASSERT_TRUE(Submit(SmallShot(2), &done_job).ok());
  const auto before = Frames(done_job.name());
  // A longer one, stopped by the shutdown part way (or, on a fast host, done).
  ASSERT_TRUE(Submit(SmallShot(6), &cut_job).ok());
  for (int i = 0; i < 3000 && Get(cut_job.name()).frames_done() < 1; ++i)
    std::this_thread::sleep_for(10ms);
  jobs_server_.reset();  // the restart
  jobs_server_ = std::make_unique<JobServer>(dir_.string(), pool_.get());
  const pb::Job again = Get(done_job.name());
  EXPECT_EQ(again.state(), pb::Job::SUCCEEDED);
  const auto after = Frames(done_job.name());
  ASSERT_EQ(after.size(), before.size());
  for (size_t k = 0; k < after.size(); ++k) EXPECT_TRUE(after[k].image() == before[k].image());
  // The cut job runs again to the end; its frames are a fresh run's.
  const auto cut = Frames(cut_job.name());
  EXPECT_EQ(WaitDone(cut_job.name()).state(), pb::Job::SUCCEEDED);
  ASSERT_EQ(cut.size(), 6u);
  pb::Job fresh;
  ASSERT_TRUE(Submit(SmallShot(6), &fresh).ok());
  const auto fresh_frames = Frames(fresh.name());
  ASSERT_EQ(fresh_frames.size(), 6u);
  for (size_t k = 0; k < 6; ++k) EXPECT_TRUE(cut[k].image() == fresh_frames[k].image()) << k;
}

}  // namespace
}  // namespace hairsim::test
