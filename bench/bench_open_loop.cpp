// (a) The open-loop plant: diagrams/dc_motor_open_loop.json run by the engine, against the same
// maths written by hand (baseline_open_loop.cpp). 500 s at Tm = 0.01 s, 10 RK4 steps per Tm.
// Each iteration is one whole run from t = 0: the engine's includes making the Simulator (the
// Context, the solver's buffers); the parse and build of the file are outside (see
// bench_parse_build.cpp). Both write one row per Tm into memory allocated once, before the
// iterations: allocated in each, its fresh pages cost page faults in some processes and not in
// others (measured: 36 against 49 ms for the engine, depending on how many iterations ran).
#include <benchmark/benchmark.h>

#include "baseline_open_loop.h"
#include "bench_engine_loop.h"

namespace blockflow::bench {
namespace {

const LoadedDiagram& open_loop() {
  static const LoadedDiagram d = load_diagram(source_dir() / "diagrams/dc_motor_open_loop.json");
  return d;
}

void open_loop_engine(benchmark::State& state) { run_engine_iterations(state, open_loop(), OpenLoopSettings{}.periods()); }
void open_loop_compiled(benchmark::State& state) {
  run_engine_iterations(state, open_loop(), OpenLoopSettings{}.periods(), true);
}

void open_loop_baseline(benchmark::State& state, void (*run)(const OpenLoopSettings&, double*)) {
  const OpenLoopSettings s;
  std::vector<double> rows(static_cast<std::size_t>(3 * s.periods()));
  for (auto _ : state) {
    run(s, rows.data());
    benchmark::DoNotOptimize(rows.data());
  }
  state.counters["steps"] = static_cast<double>(s.periods() * s.nsub);
}

BENCHMARK(open_loop_engine)->Name("open_loop/engine")->Unit(benchmark::kMillisecond);
BENCHMARK(open_loop_compiled)->Name("open_loop/engine_compiled")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(open_loop_baseline, eigen, &run_open_loop_baseline)->Name("open_loop/baseline")->Unit(benchmark::kMillisecond);
// Not in the ratio the issue sets (its baseline is written with Eigen's fixed-size types): the
// same loop with the state in scalars, which GCC compiles better (docs/performance.md).
BENCHMARK_CAPTURE(open_loop_baseline, scalar, &run_open_loop_scalar_baseline)
    ->Name("open_loop/baseline_scalar")
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace blockflow::bench
