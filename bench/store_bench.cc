// What keeping a session on disk costs a call (SessionStore::Save: the
// snapshot, written crash-safely with two fsyncs), for figure 5 dry and
// with fixative's bonds, in a directory under $TMPDIR.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "hairsim/sim/scenes.h"
#include "session_store.h"

namespace hairsim {
namespace {

void BM_SaveFigure5(benchmark::State& st) {
  const char* tmp = std::getenv("TMPDIR");
  const std::string dir = std::string(tmp ? tmp : "/tmp") + "/hairsim-store-bench";
  std::unique_ptr<SessionStore> store;
  if (!SessionStore::Open(dir, &store).ok()) {
    st.SkipWithError("cannot open the store");
    return;
  }
  StepWorkspace ws(1);
  SessionEntry e;
  e.id = "bench.figure5";
  (void)MakeFigure5Scene(static_cast<Figure5Variant>(st.range(0)), 1, &ws, &e.model, &e.state);
  for (auto _ : st) benchmark::DoNotOptimize(store->Save(e));
  st.SetLabel(Figure5VariantName(static_cast<Figure5Variant>(st.range(0))));
  st.counters["bonds"] = static_cast<double>(e.state.bonds.size());
  store->SessionRemoved(e.id);
}
BENCHMARK(BM_SaveFigure5)->Arg(0)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hairsim

BENCHMARK_MAIN();
