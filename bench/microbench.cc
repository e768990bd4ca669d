// Google Benchmark micro-benchmarks of the step's stages and of rendering
// and encoding, on the figure-5 scene (defined once in scenes.h).
#include <benchmark/benchmark.h>

#include "hairsim/renderer/encode.h"
#include "hairsim/renderer/render_pool.h"
#include "hairsim/renderer/scene_builder.h"
#include "hairsim/sim/geometry.h"
#include "hairsim/sim/scenes.h"
#include "hairsim/sim/substances.h"
#include "sim/src/collision.h"
#include "sim/src/hair_volume.h"
#include "sim/src/skeleton.h"
#include "sim/src/solve.h"

namespace hairsim {
namespace {

// A figure-5 scene stepped into the wind for a second, shared by the benchmarks.
struct Fixture {
  explicit Fixture(Figure5Variant v = Figure5Variant::kDry) : ws(1) {
    (void)MakeFigure5Scene(v, 1, &ws, &model, &state);
    for (int k = 0; k < 30; ++k) (void)Step(model, StepOptions{}, &ws, &state, nullptr);
  }
  StepWorkspace ws;
  HairModel model;
  HairState state;
};

Fixture& Shared() {
  static Fixture f;  // benchmark-local fixture, built once per process
  return f;
}

// The whole step, with each named stage reported as a counter (ms).
void BM_Step(benchmark::State& st) {
  Fixture f(static_cast<Figure5Variant>(st.range(0)));
  StepProfile total;
  for (auto _ : st) {
    StepProfile p;
    (void)Step(f.model, StepOptions{}, &f.ws, &f.state, &p);
    total.Accumulate(p);
  }
  for (int k = 0; k < kStageCount; ++k)
    st.counters[StageName(static_cast<Stage>(k))] = total.stage_ms[k] / st.iterations();
  st.SetLabel(Figure5VariantName(static_cast<Figure5Variant>(st.range(0))));
}
BENCHMARK(BM_Step)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_Forces(benchmark::State& st) {
  Fixture& f = Shared();
  SolverScratch scratch;
  for (auto _ : st) AssembleForces(f.model, f.state, true, f.ws.pool(), &scratch);
}
BENCHMARK(BM_Forces)->Unit(benchmark::kMillisecond);

// The solve from the same forces each time, on a copy of the positions and
// velocities (restored outside the timing).
void BM_Solve(benchmark::State& st) {
  Fixture& f = Shared();
  SolverScratch scratch;
  AssembleForces(f.model, f.state, true, f.ws.pool(), &scratch);
  HairState s = f.state;
  for (auto _ : st) {
    SolveImplicit(f.model, 1.0 / 30, f.ws.pool(), &scratch, &s);
    st.PauseTiming();
    s.x = f.state.x;
    s.v = f.state.v;
    st.ResumeTiming();
  }
}
BENCHMARK(BM_Solve)->Unit(benchmark::kMillisecond);

void BM_HairGridPairs(benchmark::State& st) {
  Fixture& f = Shared();
  SectionGrid grid;
  std::vector<SectionPair> pairs;
  for (auto _ : st) FindSectionPairs(f.model, f.state, 1.0, &grid, nullptr, &pairs);
  st.counters["pairs"] = static_cast<double>(pairs.size());
}
BENCHMARK(BM_HairGridPairs)->Unit(benchmark::kMillisecond);

void BM_HairContacts(benchmark::State& st) {
  Fixture& f = Shared();
  SectionGrid grid;
  std::vector<SectionPair> pairs;
  FindSectionPairs(f.model, f.state, 1.0, &grid, nullptr, &pairs);
  HairState s = f.state;
  HairContactScratch scratch;
  for (auto _ : st) {
    benchmark::DoNotOptimize(ResolveHairContacts(f.model, pairs, 1.0 / 30, nullptr, &scratch, &s));
    st.PauseTiming();
    s.x = f.state.x;  // the response moves only the positions
    st.ResumeTiming();
  }
}
BENCHMARK(BM_HairContacts)->Unit(benchmark::kMillisecond);

// The volumetric hair-hair stage on the same state: the solve's step as
// the displacement since the previous one (restored outside the timing).
void BM_HairVolume(benchmark::State& st) {
  Fixture& f = Shared();
  HairState s = f.state;
  std::vector<Vec3> x_start = f.state.x;
  for (size_t n = 0; n < x_start.size(); ++n) x_start[n] -= f.state.v[n] / 30.0;
  VolumeGrid grid;
  VolumeStats stats;
  for (auto _ : st) {
    stats = ResolveHairVolume(f.model, 1.0 / 30, x_start, nullptr, &grid, &s);
    st.PauseTiming();
    s.x = f.state.x;
    st.ResumeTiming();
  }
  st.counters["cells"] = static_cast<double>(grid.cells.size());
  st.counters["touched"] = static_cast<double>(grid.touched.size());
  st.counters["dense_cells"] = stats.dense_cells;
}
BENCHMARK(BM_HairVolume)->Unit(benchmark::kMillisecond);

// The body pass on the positions the solve leaves (restored outside the
// timing): on a state it had already resolved it found no contacts to
// push and timed about half of a step's body stage.
void BM_BodyCollision(benchmark::State& st) {
  Fixture& f = Shared();
  std::vector<Vec3> normals(f.model.nnode);
  HairState solved = f.state;
  SolverScratch scratch;
  AssembleForces(f.model, solved, true, f.ws.pool(), &scratch);
  SolveImplicit(f.model, 1.0 / 30, f.ws.pool(), &scratch, &solved);
  HairState s = solved;
  const PosedBody body(f.model.body, s.head_pose);
  int contacts = 0;
  for (auto _ : st) {
    contacts = 0;
    for (int w = 0; w < f.model.nwisp; ++w)
      contacts += ResolveBodyContacts(f.model, body, w, &s, normals.data());
    st.PauseTiming();
    s.x = solved.x;
    st.ResumeTiming();
  }
  st.counters["contacts"] = contacts;
}
BENCHMARK(BM_BodyCollision)->Unit(benchmark::kMillisecond);

void BM_LocalSkeleton(benchmark::State& st) {
  Fixture& f = Shared();
  HairState s = f.state;
  for (auto _ : st) UpdateDerived(f.model, &s);
}
BENCHMARK(BM_LocalSkeleton)->Unit(benchmark::kMillisecond);

void BM_Bonds(benchmark::State& st) {
  Fixture f(Figure5Variant::kFixative);
  for (auto _ : st) {
    HairState s = f.state;
    benchmark::DoNotOptimize(UpdateBonds(f.model, 1.0 / 30, &s));
  }
  st.counters["bonds"] = static_cast<double>(f.state.bonds.size());
}
BENCHMARK(BM_Bonds)->Unit(benchmark::kMillisecond);

void BM_StrandGeometry(benchmark::State& st) {
  Fixture& f = Shared();
  StrandGeometry g;
  for (auto _ : st) BuildStrandGeometry(f.model, f.state, 4, nullptr, &g);
}
BENCHMARK(BM_StrandGeometry)->Unit(benchmark::kMillisecond);

struct RenderFixture {
  explicit RenderFixture(StrandPath path) {
    Fixture& f = Shared();
    ok = RenderPool::Create(1, "auto", &pool, {path, 0}).ok();
    BuildStrandGeometry(f.model, f.state, 4, nullptr, &geometry);
    scene = MakeSessionScene(f.model, f.state, &geometry);
    scene.camera = Figure5Camera();
    if (ok) ok = pool->Render(scene, &image, nullptr).ok();
  }
  bool ok = false;
  std::unique_ptr<RenderPool> pool;
  StrandGeometry geometry;
  RenderScene scene;
  Image image;
};
// The renderer as the server makes it (the strand path for this GL
// implementation), or with the compute-shader strand passes forced.
RenderFixture& SharedRender(StrandPath path = StrandPath::kAuto) {
  static RenderFixture automatic(StrandPath::kAuto), compute(StrandPath::kCompute);
  return path == StrandPath::kCompute ? compute : automatic;
}

// Args: shadows (0/1), strand path (0: auto, 1: compute shaders).
void BM_Render(benchmark::State& st) {
  RenderFixture& r = SharedRender(st.range(1) != 0 ? StrandPath::kCompute : StrandPath::kAuto);
  if (!r.ok) return st.SkipWithError("no GL context");
  r.scene.shadows = st.range(0) != 0;
  RenderTimings t;
  for (auto _ : st) (void)r.pool->Render(r.scene, &r.image, &t);
  st.counters["shadow_ms"] = t.shadow_ms;
  st.counters["body_ms"] = t.body_ms;
  st.counters["hair_ms"] = t.hair_ms;
  st.SetLabel(std::string(r.scene.shadows ? "640x480 shadows" : "640x480 no shadows") +
              (st.range(1) != 0 ? ", compute shaders" : ", auto strand path"));
}
BENCHMARK(BM_Render)
    ->Args({1, 0})
    ->Args({0, 0})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_EncodePng(benchmark::State& st) {
  RenderFixture& r = SharedRender();
  std::string out;
  for (auto _ : st) (void)EncodePng(r.image, static_cast<int>(st.range(0)), &out);
  st.counters["bytes"] = static_cast<double>(out.size());
}
BENCHMARK(BM_EncodePng)->Arg(1)->Arg(6)->Unit(benchmark::kMillisecond);

void BM_EncodeJpeg(benchmark::State& st) {
  RenderFixture& r = SharedRender();
  std::string out;
  for (auto _ : st) (void)EncodeJpeg(r.image, 85, &out);
  st.counters["bytes"] = static_cast<double>(out.size());
}
BENCHMARK(BM_EncodeJpeg)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hairsim

BENCHMARK_MAIN();
