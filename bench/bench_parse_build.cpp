// Reading, parsing and building a 10 000-block diagram file (the gain chain of
// bench_gain_chain.cpp with 10 000 gains: 10 002 blocks, 10 001 connections): what
// `blockflow validate` and `blockflow run` do before time starts.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <fstream>

#include "engine_runs.h"

namespace blockflow::bench {
namespace {

void parse_build(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("blockflow_bench_chain_" + std::to_string(getpid()) + ".json");
  {
    std::ofstream out(file, std::ios::binary);
    out << gain_chain_json(n, 100);
  }
  int blocks = 0;
  for (auto _ : state) {
    auto d = std::make_unique<LoadedDiagram>(load_diagram(file));
    blocks = d->diagram->num_blocks();
    benchmark::DoNotOptimize(d->diagram.get());
    state.PauseTiming();  // tearing down is not part of it
    d.reset();
    state.ResumeTiming();
  }
  std::filesystem::remove(file);
  state.counters["blocks"] = blocks;
}

BENCHMARK(parse_build)->Name("parse_build")->ArgName("N")->Arg(10000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace blockflow::bench
