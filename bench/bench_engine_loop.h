#pragma once
// The engine's side of a benchmark against a hand-written baseline: each iteration is one whole
// run from t = 0 (making the Simulator, its Context and buffers, included; parsing and building
// the file not), recording into memory allocated once, before the iterations.
#include <benchmark/benchmark.h>

#include "engine_runs.h"

namespace blockflow::bench {

inline void run_engine_iterations(benchmark::State& state, const LoadedDiagram& d, long long rows) {
  long long steps = 0;
  BufferObserver recorded(rows);
  for (auto _ : state) {
    Simulator sim(*d.diagram, d.spec.simulation);
    sim.add_observer(&recorded);
    sim.run();
    benchmark::DoNotOptimize(recorded.rows(0).data());
    steps = sim.steps();
  }
  state.counters["steps"] = static_cast<double>(steps);
}

}  // namespace blockflow::bench
