// The hand-written direct scheme (bench/baseline_direct.cpp) computes what the engine computes
// for diagrams/fig1_direct.json over the whole 500 s, from the same seeded weights, so that
// benchmarking one against the other compares the same work: every value the diagram's scopes
// record, and its MSE metrics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "baseline_direct.h"
#include "engine_runs.h"

namespace blockflow::bench {
namespace {

// nsub: RK4 steps per control period, 10 as in the diagram, or 1 (max_step = Tm), the variant
// the benchmarks run to tell the plant's share of the time from the controllers'.
void expect_baseline_equals_engine(int nsub) {
  LoadedDiagram d = load_diagram(source_dir() / "diagrams/fig1_direct.json");
  DirectSettings s;
  s.nsub = nsub;
  if (nsub != 10) d.spec.simulation.max_step = s.Tm / nsub;
  ASSERT_EQ(d.spec.simulation.t_end, s.t_end);
  ASSERT_EQ(d.spec.simulation.max_step, s.Tm / s.nsub);
  const std::uint64_t seed = d.spec.parameters.at("seed").get<std::uint64_t>();

  BufferObserver engine(s.steps());
  Simulator sim(*d.diagram, d.spec.simulation);
  sim.add_observer(&engine);
  sim.run();

  std::vector<DirectRow> rows(static_cast<std::size_t>(s.steps()));
  const DirectMetrics metrics = run_direct_baseline(s, direct_weights_from_seed(seed), rows.data());

  // The scopes, in the diagram's order, and the baseline's field for each of their columns.
  struct Column {
    const char* scope;
    const char* name;
    double DirectRow::*field;
  };
  const Column columns[] = {
      {"tracking", "r", &DirectRow::r},           {"tracking", "y", &DirectRow::y},
      {"tracking", "u", &DirectRow::u},           {"identifiers", "y_n", &DirectRow::y_n},
      {"identifiers", "yhat", &DirectRow::yhat},  {"identifiers", "yhat1", &DirectRow::yhat1},
      {"identifiers", "yhat2", &DirectRow::yhat2}, {"controllers", "nfb", &DirectRow::nfb},
      {"controllers", "nff", &DirectRow::nff},    {"controllers", "U", &DirectRow::u_mix},
      {"mse", "mse_total", &DirectRow::mse_total}};
  const auto& recorders = d.diagram->recorders();
  for (const Column& col : columns) {
    SCOPED_TRACE(std::string(col.scope) + "." + col.name);
    int rec = -1, c = -1;
    for (std::size_t i = 0; i < recorders.size(); ++i)
      if (recorders[i].id == col.scope) {
        rec = static_cast<int>(i);
        c = static_cast<int>(std::find(recorders[i].columns.begin(), recorders[i].columns.end(), col.name) -
                             recorders[i].columns.begin());
        ASSERT_LT(c, static_cast<int>(recorders[i].columns.size()));
      }
    ASSERT_GE(rec, 0);
    const std::size_t width = 1 + recorders[rec].columns.size();
    const std::vector<double>& e = engine.rows(rec);
    ASSERT_EQ(e.size(), rows.size() * width);
    double worst = 0.0, largest = 0.0;
    for (std::size_t k = 0; k < rows.size(); ++k) {
      ASSERT_EQ(e[k * width], rows[k].t) << "step " << k;
      const double b = rows[k].*col.field;
      worst = std::max(worst, std::fabs(e[k * width + 1 + c] - b));
      largest = std::max(largest, std::fabs(b));
    }
    EXPECT_LE(worst, 1e-9 * std::max(1.0, largest)) << "largest |value| " << largest;
    std::printf("%-12s %-10s largest |value| %-10.4g largest |engine - baseline| %.3g\n", col.scope, col.name,
                largest, worst);
  }
  for (const auto& [name, value] : sim.metrics()) {
    const double want = name == "mse_total" ? metrics.mse_total : name == "mse_first70" ? metrics.mse_first70
                                                                                        : metrics.mse_last70;
    EXPECT_NEAR(value, want, 1e-9 * want) << name;
    std::printf("%-12s engine %.12g baseline %.12g\n", name.c_str(), value, want);
  }
}

TEST(DirectBaseline, equals_the_engine_running_fig1_direct_json) { expect_baseline_equals_engine(10); }

TEST(DirectBaseline, equals_the_engine_with_one_rk4_step_per_period) { expect_baseline_equals_engine(1); }

}  // namespace
}  // namespace blockflow::bench
