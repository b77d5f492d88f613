#pragma once
// `blockflow sweep`: runs one diagram for each value of one parameter (a seed, a gain) and
// prints every run's metrics with their mean and worst (docs/simulation.md#sweeps).
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

namespace blockflow::cli {

struct SweepOptions {
  std::string diagram;
  std::string values;  // NAME=V1,V2,... or NAME=A..B (whole numbers)
  std::vector<std::string> sets;
  std::optional<double> t_end;
  std::vector<std::string> plugins;
  int jobs = 1;
  bool json = false;
};

void add_sweep_command(CLI::App& app, SweepOptions& options);
// 0 every run completed; 2 bad diagram or usage; 3 a run failed (its row says why).
int run_sweep_command(const SweepOptions& options);

}  // namespace blockflow::cli
