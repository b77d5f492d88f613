// The cost of one major step of a chain of N gain blocks (a sampled sine -> N gains -> a
// scope, all at 0.01 s), for N = 10 ... 100 000. Per block and step it must stay flat: the loop
// is linear in the blocks and does not slow down when the signal buffer and the blocks no
// longer fit in the caches. Each iteration runs about 2 million block-steps from t = 0 with a
// Simulator made outside the timing; the diagram is built once per N.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <map>

#include "engine_runs.h"

namespace blockflow::bench {
namespace {

long long steps_for(int n) { return std::max<long long>(20, 2'000'000 / n); }

const LoadedDiagram& chain(int n) {
  static std::map<int, LoadedDiagram> built;
  auto it = built.find(n);
  if (it == built.end()) it = built.emplace(n, parse_and_build(gain_chain_json(n, steps_for(n)))).first;
  return it->second;
}

void gain_chain(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const LoadedDiagram& d = chain(n);
  long long major_steps = 0;
  for (auto _ : state) {
    state.PauseTiming();
    auto sim = std::make_unique<Simulator>(*d.diagram, d.spec.simulation);
    state.ResumeTiming();
    sim->run();
    benchmark::DoNotOptimize(sim->context().signals.data());
    major_steps = sim->major_steps();
    state.PauseTiming();
    sim.reset();
    state.ResumeTiming();
  }
  state.counters["steps"] = static_cast<double>(major_steps);
  state.counters["blocks"] = n;
}

BENCHMARK(gain_chain)->Name("gain_chain")->ArgName("N")->Arg(10)->Arg(100)->Arg(1000)->Arg(10000)->Arg(100000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace blockflow::bench
