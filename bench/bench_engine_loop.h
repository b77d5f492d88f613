#pragma once
// The engine's side of a benchmark against a hand-written baseline: each iteration is one whole
// run from t = 0 (making the Simulator, its Context and buffers, included; parsing and building
// the file not), recording into memory allocated once, before the iterations.
#include <benchmark/benchmark.h>

#include "engine_runs.h"

namespace blockflow::bench {

// compiled: the run in compiled mode (docs/compiled.md). Its code is compiled once, before the
// iterations (the process keeps what it compiled); each iteration's Simulator still generates
// the source and finds it compiled.
inline void run_engine_iterations(benchmark::State& state, const LoadedDiagram& d, long long rows, bool compiled = false) {
  long long steps = 0;
  BufferObserver recorded(rows);
  SimulationSettings settings = d.spec.simulation;
  settings.compiled = compiled;
  if (compiled) Simulator warm(*d.diagram, settings);
  for (auto _ : state) {
    Simulator sim(*d.diagram, settings);
    sim.add_observer(&recorded);
    sim.run();
    benchmark::DoNotOptimize(recorded.rows(0).data());
    steps = sim.steps();
  }
  state.counters["steps"] = static_cast<double>(steps);
}

}  // namespace blockflow::bench
