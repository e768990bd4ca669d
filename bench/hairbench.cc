// hairbench: runs a named scenario and prints one JSON object of timings.
//   hairbench --scenario NAME --frames N [--threads T] [--width W --height H] [--json]
//             [--no-render] [--no-rpc] [--max-strand-stride K]
//             [--interaction pairwise|volumetric] [--children N]
// Scenarios: figure5, figure5-wet, figure5-fixative, every-strand, and
// figure5-wisps-N (figure 5 with N wisps, for scaling).
// A frame is 1/30 s of simulated time. rpc_frame_ms is one StepSession plus
// one RenderFrame (JPEG) round trip through a real gRPC server on loopback TCP.
// host_parallelism: how many cores' worth of work the host ran at once when
// asked for all of them, probed before the simulation and again after it,
// the larger of the two (shared VMs sometimes give less than they show:
// two-thread figures mean little when it is near 1). Probed once at the
// start it could read ~1 with both cores free while a process started
// beside it, as a pipe's reader does (`hairbench ... | python3`).
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "convert.h"
#include "hairsim/renderer/encode.h"
#include "hairsim/renderer/render_pool.h"
#include "hairsim/renderer/scene_builder.h"
#include "hairsim/sim/cpu_check.h"
#include "hairsim/sim/geometry.h"
#include "hairsim/sim/scenes.h"
#include "hairsim/sim/substances.h"
#include "service.h"

using namespace hairsim;
using Clock = std::chrono::steady_clock;

namespace {

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

struct Stats {
  double median = 0, p90 = 0;
};
Stats Summarise(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = v[v.size() / 2];
  s.p90 = v[std::min(v.size() - 1, static_cast<size_t>(0.9 * v.size()))];
  return s;
}

struct Scenario {
  std::string groom_preset = "figure5";
  int wisps = 484, strands = 20;
  Figure5Variant variant = Figure5Variant::kDry;
  HairInteraction interaction = HairInteraction::kPairwise;
  int children = -1;  // interpolated children per wisp; -1: the groom's
};

bool ParseScenario(const std::string& name, Scenario* s) {
  if (name == "figure5") return true;
  if (name == "figure5-wet") return s->variant = Figure5Variant::kWet, true;
  if (name == "figure5-fixative") return s->variant = Figure5Variant::kFixative, true;
  if (name == "every-strand") return s->wisps = 9680, s->strands = 1, true;
  if (name.rfind("figure5-wisps-", 0) == 0) {
    s->wisps = std::atoi(name.c_str() + 14);
    s->strands = 9680 / std::max(1, s->wisps);
    return s->wisps > 0;
  }
  return false;
}

// The figure-5 scene with the scenario's wisp and strand counts.
Status MakeScene(const Scenario& sc, StepWorkspace* ws, HairModel* m, HairState* s) {
  GroomDef g;
  if (Status st = GroomPreset(sc.groom_preset, 1, &g); !st.ok()) return st;
  g.wisp_count = sc.wisps;
  // Same hair, cut into more, thinner wisps (as the service does).
  SetStrandsPerWisp(std::max(1, sc.strands), &g);
  if (sc.children >= 0) g.children_per_wisp = sc.children;
  MaterialDef material;
  material.hair_interaction = sc.interaction;
  if (Status st = BuildModel(g, material, BodyDef{}, m); !st.ok()) return st;
  *s = MakeRestState(*m);
  s->env.wind = Figure5Wind();
  if (sc.variant == Figure5Variant::kWet) return ApplyWater(*m, Region::All(), 1.0, s, nullptr);
  if (sc.variant == Figure5Variant::kFixative)
    return ApplyFixative(*m, Region::All(), 1.0, 1.0, s, ws, nullptr);
  return Status::Ok();
}

// The same fixed chain of integer work (~25 ms) on one thread, then on every
// hardware thread at once: n * t(one) / t(all), the median of three tries.
// The work is long enough for the kernel to spread the threads over the
// cores; a shorter probe reads ~1 when a process starts beside it.
double HostParallelism() {
  auto work = [] {
    uint64_t x = 1;
    for (int i = 0; i < 20000000; ++i) x = x * 6364136223846793005ull + 1442695040888963407ull;
    return x;
  };
  const int n = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 64u));
  std::vector<uint64_t> sink(n);
  std::vector<double> tries;
  for (int attempt = 0; attempt < 3; ++attempt) {
    auto t0 = Clock::now();
    sink[0] = work();
    const double one = Ms(t0, Clock::now());
    t0 = Clock::now();
    std::vector<std::thread> threads;
    for (int k = 0; k < n; ++k) threads.emplace_back([&, k] { sink[k] = work(); });
    for (auto& t : threads) t.join();
    tries.push_back(std::min(n * one / Ms(t0, Clock::now()), static_cast<double>(n)));
  }
  volatile uint64_t keep = sink[0];  // the work is not optimised away
  (void)keep;
  return Summarise(tries).median;
}

int Fail(const std::string& m) {
  std::fprintf(stderr, "hairbench: %s\n", m.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (!hairsim::CpuRunsThisBuild()) return 1;
  std::string scenario_name = "figure5";
  int frames = 60, threads = 1, width = 640, height = 480;
  int max_strand_stride = RenderScene{}.max_strand_stride;
  bool render = true, rpc = true;
  std::string interaction = "pairwise";
  int children = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--scenario")
      scenario_name = next();
    else if (a == "--frames")
      frames = std::atoi(next().c_str());
    else if (a == "--threads")
      threads = std::atoi(next().c_str());
    else if (a == "--width")
      width = std::atoi(next().c_str());
    else if (a == "--height")
      height = std::atoi(next().c_str());
    else if (a == "--max-strand-stride")
      max_strand_stride = std::atoi(next().c_str());
    else if (a == "--no-render")
      render = false;
    else if (a == "--no-rpc")
      rpc = false;
    else if (a == "--interaction")
      interaction = next();
    else if (a == "--children")
      children = std::atoi(next().c_str());
    else if (a == "--json") {
    } else
      return Fail("unknown argument " + a);
  }
  Scenario sc;
  if (!ParseScenario(scenario_name, &sc)) return Fail("unknown scenario " + scenario_name);
  sc.children = children;
  if (!ParseHairInteraction(interaction, &sc.interaction))
    return Fail("--interaction: '" + interaction + "' is not pairwise or volumetric");
  if (frames < 1 || threads < 1) return Fail("--frames and --threads must be at least 1");

  double host_parallelism = HostParallelism();
  StepWorkspace ws(threads);
  HairModel m;
  HairState s;
  if (Status st = MakeScene(sc, &ws, &m, &s); !st.ok()) return Fail(st.message());

  // Simulation: per-frame wall time and per-stage times.
  std::vector<double> sim_ms;
  std::vector<std::vector<double>> stage_ms(kStageCount);
  int64_t body_contacts = 0;  // capsules pushed out of the body, all frames
  for (int f = 0; f < frames; ++f) {
    StepProfile p;
    const auto t0 = Clock::now();
    if (Status st = Step(m, StepOptions{}, &ws, &s, &p); !st.ok()) return Fail(st.message());
    sim_ms.push_back(Ms(t0, Clock::now()));
    for (int k = 0; k < kStageCount; ++k) stage_ms[k].push_back(p.stage_ms[k]);
    body_contacts += p.body_contacts;
  }

  host_parallelism = std::max(host_parallelism, HostParallelism());

  // Rendering and encoding of the final state, and the render's passes
  // (RenderTimings, in its order).
  std::vector<double> render_ms;
  constexpr int kRenderPasses = 6;
  const char* const pass_name[kRenderPasses] = {"upload", "shadow",    "body",
                                                "hair",   "composite", "readback"};
  std::vector<double> pass_ms[kRenderPasses];
  double png_ms = 0, jpeg_ms = 0;
  int strand_stride = 0;  // of the rendered frames (0: none)
  std::string renderer = "none";
  std::unique_ptr<RenderPool> pool;
  if (render) {
    if (Status st = RenderPool::Create(1, "auto", &pool); !st.ok()) return Fail(st.message());
    renderer = pool->description();
    StrandGeometry g;
    RenderScene scene = MakeSessionScene(m, s, &g);
    scene.camera = Figure5Camera();
    scene.width = width;
    scene.height = height;
    scene.max_strand_stride = max_strand_stride;
    // As the service builds it: only the strands the view may draw.
    std::vector<int> wisp_stride;
    BuildViewStrands(scene, m, s, 4, ws.pool(), &wisp_stride, &g);
    Image img;
    for (int r = 0; r < std::min(frames, 10) + 1; ++r) {
      RenderTimings rt;
      if (Status st = pool->Render(scene, &img, &rt); !st.ok()) return Fail(st.message());
      if (r > 0) {  // the first warms caches and buffers
        render_ms.push_back(rt.total_ms);
        const double pass[] = {rt.upload_ms, rt.shadow_ms,    rt.body_ms,
                               rt.hair_ms,   rt.composite_ms, rt.readback_ms};
        for (int k = 0; k < kRenderPasses; ++k) pass_ms[k].push_back(pass[k]);
      }
      strand_stride = rt.strand_stride;
    }
    std::vector<double> png, jpg;
    for (int r = 0; r < 10; ++r) {
      std::string bytes;
      auto t0 = Clock::now();
      (void)EncodePng(img, 1, &bytes);
      png.push_back(Ms(t0, Clock::now()));
      t0 = Clock::now();
      (void)EncodeJpeg(img, 85, &bytes);
      jpg.push_back(Ms(t0, Clock::now()));
    }
    png_ms = Summarise(png).median;
    jpeg_ms = Summarise(jpg).median;
  }

  // One StepSession + RenderFrame round trip through a real server on loopback TCP.
  Stats rpc_stats;
  // Medians of the server's own timings within those round trips, ms.
  double rpc_step_ms = 0, rpc_geometry_ms = 0, rpc_render_ms = 0, rpc_encode_ms = 0;
  int rpc_strand_stride = 0;
  if (render && rpc) {
    SessionLimits limits;
    limits.step_threads = threads;
    SessionManager sessions("bench", limits);
    HairSimulationService service(&sessions, pool.get());
    grpc::ServerBuilder b;
    int port = 0;
    b.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    b.RegisterService(&service);
    auto server = b.BuildAndStart();
    auto stub = v1::HairSimulation::NewStub(grpc::CreateChannel(
        "127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
    v1::CreateSessionRequest cr;
    cr.mutable_groom()->set_preset("figure5");
    cr.mutable_groom()->set_wisp_count(sc.wisps);
    cr.mutable_groom()->set_strands_per_wisp(std::max(1, sc.strands));
    if (sc.children >= 0) cr.mutable_groom()->set_children_per_wisp(sc.children);
    cr.set_hair_interaction(HairInteractionToProto(sc.interaction));
    cr.mutable_environment()->mutable_wind()->set_speed(Figure5Wind().speed);
    v1::CreateSessionResponse created;
    grpc::ClientContext c0;
    if (!stub->CreateSession(&c0, cr, &created).ok()) return Fail("rpc: create failed");
    std::vector<double> trips, step, geometry, renders, encode;
    for (int r = 0; r < std::min(frames, 10) + 1; ++r) {
      const auto t0 = Clock::now();
      v1::StepSessionRequest sr;
      sr.set_name(created.session().name());
      sr.set_frames(1);
      v1::StepSessionResponse sresp;
      grpc::ClientContext c1;
      if (!stub->StepSession(&c1, sr, &sresp).ok()) return Fail("rpc: step failed");
      v1::RenderFrameRequest rr;
      rr.set_name(created.session().name());
      rr.mutable_options()->set_width(width);
      rr.mutable_options()->set_height(height);
      rr.mutable_options()->set_encoding(v1::JPEG);
      rr.mutable_options()->mutable_camera()->set_view("three-quarter");
      rr.mutable_options()->set_max_strand_stride(max_strand_stride);
      v1::RenderFrameResponse rresp;
      grpc::ClientContext c2;
      if (!stub->RenderFrame(&c2, rr, &rresp).ok()) return Fail("rpc: render failed");
      if (r == 0) continue;  // the first round trip warms the server up
      trips.push_back(Ms(t0, Clock::now()));
      step.push_back(sresp.profile().total_ms());
      geometry.push_back(rresp.timings().geometry_ms());
      renders.push_back(rresp.timings().render_ms());
      rpc_strand_stride = rresp.timings().strand_stride();
      encode.push_back(rresp.timings().encode_ms());
    }
    rpc_stats = Summarise(trips);
    rpc_step_ms = Summarise(step).median;
    rpc_geometry_ms = Summarise(geometry).median;
    rpc_render_ms = Summarise(renders).median;
    rpc_encode_ms = Summarise(encode).median;
    server->Shutdown();
  }

  const Stats sim = Summarise(sim_ms), ren = Summarise(render_ms);
  std::printf(
      "{\"scenario\":\"%s\",\"interaction\":\"%s\",\"wisps\":%d,\"strands\":%d,\"nodes\":%d,"
      "\"threads\":%d,\"frames\":%d,",
      scenario_name.c_str(), HairInteractionName(sc.interaction), m.nwisp, m.nwisp * m.nstrand,
      m.NodeCount(), threads, frames);
  std::printf("\"sim_ms_per_frame\":{\"median\":%.3f,\"p90\":%.3f},", sim.median, sim.p90);
  std::printf("\"render_ms_per_frame\":{\"median\":%.3f,\"p90\":%.3f},", ren.median, ren.p90);
  std::printf("\"strand_stride\":%d,", strand_stride);
  std::printf("\"render_passes_ms\":{");
  for (int k = 0; k < kRenderPasses; ++k)
    std::printf("%s\"%s\":%.3f", k ? "," : "", pass_name[k],
                pass_ms[k].empty() ? 0.0 : Summarise(pass_ms[k]).median);
  std::printf("},");
  std::printf("\"stages\":{");
  for (int k = 0; k < kStageCount; ++k)
    std::printf("%s\"%s\":%.3f", k ? "," : "", StageName(static_cast<Stage>(k)),
                Summarise(stage_ms[k]).median);
  std::printf("},\"encode_png_ms\":%.3f,\"encode_jpeg_ms\":%.3f,", png_ms, jpeg_ms);
  std::printf("\"rpc_frame_ms\":{\"median\":%.3f,\"p90\":%.3f},", rpc_stats.median, rpc_stats.p90);
  std::printf("\"rpc_parts_ms\":{\"step\":%.3f,\"geometry\":%.3f,\"render\":%.3f,\"encode\":%.3f},",
              rpc_step_ms, rpc_geometry_ms, rpc_render_ms, rpc_encode_ms);
  std::printf("\"rpc_strand_stride\":%d,", rpc_strand_stride);
  std::printf("\"width\":%d,\"height\":%d,\"bonds\":%zu,\"renderer\":\"%s\",", width, height,
              s.bonds.size(), renderer.c_str());
  std::printf("\"body_contacts_per_frame\":%.1f,", static_cast<double>(body_contacts) / frames);
  std::printf("\"host_parallelism\":%.2f}\n", host_parallelism);
  return 0;
}
