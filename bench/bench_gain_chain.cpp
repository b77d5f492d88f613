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

constexpr int kSizes[] = {10, 100, 1'000, 10'000, 100'000};

long long steps_for(int n) { return std::max<long long>(20, 2'000'000 / n); }

// Every chain is built at the first use of any, one after the other: built later, between other
// benchmarks' allocations and frees, a chain's blocks land in scattered memory and the
// measurement says more about the allocator's history than about the loop (N = 10 000 measured
// 5.4 ns per block and step built first, 10-15 ns built after the parse benchmark).
const LoadedDiagram& chain(int n) {
  static const std::map<int, LoadedDiagram> built = [] {
    std::map<int, LoadedDiagram> m;
    for (int size : kSizes) m.emplace(size, parse_and_build(gain_chain_json(size, steps_for(size))));
    return m;
  }();
  return built.at(n);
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

BENCHMARK(gain_chain)->Name("gain_chain")->ArgName("N")->Apply([](benchmark::internal::Benchmark* b) {
  for (int n : kSizes) b->Arg(n);
})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace blockflow::bench
