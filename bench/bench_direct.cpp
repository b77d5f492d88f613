// (b) The paper's direct scheme, Fig. 1: diagrams/fig1_direct.json run by the engine against the
// same maths written by hand from SPEC §S1-§S9 (baseline_direct.cpp), 500 s at Tm = 0.01 s with
// the same RTNN sizes, learning rules and seeded weights (the diagram's seed). As for (a), each
// iteration is a whole run from t = 0; both keep in memory (allocated once, before the
// iterations) one row per step of what the diagram's scopes record.
#include <benchmark/benchmark.h>

#include "baseline_direct.h"
#include "bench_engine_loop.h"

namespace blockflow::bench {
namespace {

const LoadedDiagram& fig1() {
  static const LoadedDiagram d = load_diagram(source_dir() / "diagrams/fig1_direct.json");
  return d;
}

// The same diagram with one RK4 step per control period (max_step = Tm): the plant's share of
// the time shrinks tenfold, which tells it from the controllers' (docs/performance.md).
const LoadedDiagram& fig1_one_rk4_step() {
  static const LoadedDiagram d = [] {
    LoadedDiagram l = load_diagram(source_dir() / "diagrams/fig1_direct.json");
    l.spec.simulation.max_step = DirectSettings{}.Tm;
    return l;
  }();
  return d;
}

void direct_engine(benchmark::State& state) { run_engine_iterations(state, fig1(), DirectSettings{}.steps()); }
void direct_compiled(benchmark::State& state) { run_engine_iterations(state, fig1(), DirectSettings{}.steps(), true); }
void direct_engine_one_rk4_step(benchmark::State& state) {
  run_engine_iterations(state, fig1_one_rk4_step(), DirectSettings{}.steps());
}

void direct_baseline(benchmark::State& state, bool active_pair_only, int nsub) {
  DirectSettings s;
  s.active_pair_only = active_pair_only;
  s.nsub = nsub;
  const DirectWeights w = direct_weights_from_seed(fig1().spec.parameters.at("seed").get<std::uint64_t>());
  std::vector<DirectRow> rows(static_cast<std::size_t>(s.steps()));
  for (auto _ : state) {
    const DirectMetrics m = run_direct_baseline(s, w, rows.data());
    benchmark::DoNotOptimize(rows.data());
    benchmark::DoNotOptimize(m);
  }
  state.counters["steps"] = static_cast<double>(s.steps() * s.nsub);
}

BENCHMARK(direct_engine)->Name("direct/engine")->Unit(benchmark::kMillisecond);
BENCHMARK(direct_compiled)->Name("direct/engine_compiled")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(direct_baseline, both_pairs, false, 10)->Name("direct/baseline")->Unit(benchmark::kMillisecond);
// Not in the ratio: the shortcut that evaluates only the controller pair whose crisp weight is 1.
BENCHMARK_CAPTURE(direct_baseline, active_pair_only, true, 10)
    ->Name("direct/baseline_active_pair_only")
    ->Unit(benchmark::kMillisecond);
// Not in the ratio either: both with one RK4 step per period, to split the time (above).
BENCHMARK(direct_engine_one_rk4_step)->Name("direct_one_rk4_step/engine")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(direct_baseline, one_rk4_step, false, 1)
    ->Name("direct_one_rk4_step/baseline")
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace blockflow::bench
