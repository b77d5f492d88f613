#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "blockflow/diagram_builder.h"
#include "unit/block_test_util.h"

// The tracking metric of SPEC §S11: MSE%(W) = 100 * sum_W (r - y)^2 / sum_W r^2 over the hits
// t_k of the block with from <= t_k < to; the output is the same quantity so far, 0 while no
// sample with r != 0 has been taken; the final value is the metric metrics.<id> (NaN/null when
// sum r^2 = 0). The expected values are summed by hand from the known r and y sequences.

namespace {

using blockflow::testing::builtin_registry;
using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

// r and y from `sources` (JSON objects) wired by `wiring` into the mse block "m" with `params`;
// a scope records m.y at the block's own period.
std::string mse_diagram(const std::string& sources, const std::string& wiring, const std::string& params,
                        double period = 0.1, double t_end = 1.0) {
  return diagram("[" + sources + R"(,
      {"id": "m", "type": "mse", "params": )" + params + R"(},
      {"id": "log", "type": "scope", "params": {"period": )" + std::to_string(period) + R"(}}])",
                 "[" + wiring + R"(, {"from": "m.y", "to": "log.u1"}])",
                 R"({"t_end": )" + std::to_string(t_end) + R"(, "solver": "rk4", "max_step": 0.01})");
}

// Runs the diagram and returns the metrics the blocks report at the end, with the number of
// samples the mse block "m" counted (its third discrete state).
struct Measured {
  std::vector<std::pair<std::string, double>> metrics;
  double samples = -1;
};
Measured measure(const std::string& text) {
  blockflow::DiagramSpec spec = blockflow::parse_diagram(text, "t.json");
  auto d = blockflow::build_diagram(spec, builtin_registry());
  blockflow::Simulator sim(*d, spec.simulation);
  sim.run();
  Measured m;
  m.metrics = sim.metrics();
  const int b = d->find_block("m");
  if (b >= 0) m.samples = sim.context().xd[d->layout(b).xd_offset + 2];
  return m;
}

double metric(const Measured& m, const std::string& key) {
  for (const auto& [k, v] : m.metrics)
    if (k == key) return v;
  ADD_FAILURE() << "no metric " << key;
  return -1.0;
}

constexpr const char* kConstants = R"({"id": "r", "type": "constant", "params": {"value": 2}},
                                      {"id": "y", "type": "constant", "params": {"value": 1}})";
constexpr const char* kRY = R"({"from": "r.y", "to": "m.reference"}, {"from": "y.y", "to": "m.output"})";

// r = 2, y = 1 at each of the 10 hits of [0, 1): 100 * 10 * 1 / (10 * 4) = 25 %, and so after
// every sample.
TEST(Mse, ConstantSignalsGiveTwentyFivePercent) {
  const std::string text = mse_diagram(kConstants, kRY, R"({"period": 0.1})");
  const Measured m = measure(text);
  ASSERT_EQ(m.metrics.size(), 1u);
  EXPECT_EQ(m.metrics[0].first, "m");
  EXPECT_DOUBLE_EQ(m.metrics[0].second, 25.0);
  EXPECT_EQ(m.samples, 10.0);
  auto r = run_json(text);
  const auto y = r.recorder.trace("log").column("m.y");
  ASSERT_EQ(y.size(), 10u);
  for (double v : y) EXPECT_DOUBLE_EQ(v, 25.0);
}

// r = clock, y = 0: every sample has (r - y)^2 = r^2, so 100 %. The first sample has r = 0: the
// running value is 0 there (no sample with r != 0 yet), then 100.
TEST(Mse, ZeroOutputAgainstARampIsOneHundredPercent) {
  const std::string text = mse_diagram(R"({"id": "r", "type": "clock"},
                                          {"id": "y", "type": "constant", "params": {"value": 0}})",
                                       kRY, R"({"period": 0.1})");
  EXPECT_NEAR(metric(measure(text), "m"), 100.0, 1e-12);
  auto r = run_json(text);
  const auto y = r.recorder.trace("log").column("m.y");
  ASSERT_EQ(y.size(), 10u);
  EXPECT_EQ(y[0], 0.0);
  for (std::size_t k = 1; k < y.size(); ++k) EXPECT_NEAR(y[k], 100.0, 1e-12) << "k = " << k;
}

// The window [from, to) takes the sample at `from` and not the one at `to`. At period 0.3 the
// ticks are the decimals 0.9 and 1.8 themselves (3 * 0.3 would be 0.8999999999999999 and
// 6 * 0.3 1.7999999999999998, which the window's 1e-9 slack also absorbs). With r = 1, y = clock
// and [0.9, 1.8) the samples are t = 0.9, 1.2, 1.5 (3 of them):
//   100 * ((1 - 0.9)^2 + (1 - 1.2)^2 + (1 - 1.5)^2) / 3 = 100 * (0.01 + 0.04 + 0.25) / 3 = 10 %
// (without the sample at 0.9: 14.5 %; with the one at 1.8: 100 * 0.94 / 4 = 23.5 %).
TEST(Mse, WindowIncludesFromAndExcludesTo) {
  const std::string text = mse_diagram(R"({"id": "r", "type": "constant", "params": {"value": 1}},
                                          {"id": "y", "type": "clock"})",
                                       kRY, R"({"period": 0.3, "from": 0.9, "to": 1.8})", 0.3, 3.0);
  auto r = run_json(text);
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.t.size(), 10u);  // hits 0, 0.3, ..., 2.7
  ASSERT_EQ(tr.t[3], 0.9);      // on the boundaries exactly
  ASSERT_EQ(tr.t[6], 1.8);
  const Measured m = measure(text);
  EXPECT_EQ(m.samples, 3.0);
  EXPECT_NEAR(metric(m, "m"), 10.0, 1e-9);
}

// The output is the running value: r = 1, y = clock, period 0.1, window [0.3, 0.7):
//   k = 0, 1, 2 (before the window): 0
//   k = 3: 100 * 0.49 / 1                          = 49
//   k = 4: 100 * (0.49 + 0.36) / 2                 = 42.5
//   k = 5: 100 * (0.49 + 0.36 + 0.25) / 3          = 36.666...
//   k = 6: 100 * (0.49 + 0.36 + 0.25 + 0.16) / 4   = 31.5
//   k = 7, 8, 9 (after the window): held at 31.5, which is also the metric (4 samples).
TEST(Mse, OutputIsTheRunningValue) {
  const std::string text = mse_diagram(R"({"id": "r", "type": "constant", "params": {"value": 1}},
                                          {"id": "y", "type": "clock"})",
                                       kRY, R"({"period": 0.1, "from": 0.3, "to": 0.7})");
  auto r = run_json(text);
  const auto y = r.recorder.trace("log").column("m.y");
  const std::vector<double> want = {0, 0, 0, 49, 42.5, 110.0 / 3.0, 31.5, 31.5, 31.5, 31.5};
  ASSERT_EQ(y.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(y[k], want[k], 1e-9) << "k = " << k;
  const Measured m = measure(text);
  EXPECT_EQ(m.samples, 4.0);
  EXPECT_NEAR(metric(m, "m"), 31.5, 1e-9);
}

// sum r^2 = 0: the metric is undefined (NaN in sim.metrics(), null in summary.json) and the
// running output stays 0. Both with r = 0 throughout and with a window after the end of the run.
TEST(Mse, MetricIsNaNWhenTheReferenceIsZero) {
  {
    const std::string text = mse_diagram(R"({"id": "r", "type": "constant", "params": {"value": 0}},
                                            {"id": "y", "type": "constant", "params": {"value": 1}})",
                                         kRY, R"({"period": 0.1})");
    const Measured m = measure(text);
    EXPECT_TRUE(std::isnan(metric(m, "m")));
    EXPECT_EQ(m.samples, 10.0);
    auto r = run_json(text);
    for (double v : r.recorder.trace("log").column("m.y")) EXPECT_EQ(v, 0.0);
  }
  {
    const Measured m = measure(mse_diagram(kConstants, kRY, R"({"period": 0.1, "from": 5})"));
    EXPECT_TRUE(std::isnan(metric(m, "m")));
    EXPECT_EQ(m.samples, 0.0);
  }
}

TEST(Mse, RejectsAWindowThatEndsBeforeItStarts) {
  // blocks: 0 = r, 1 = y, 2 = m
  expect_rejected(mse_diagram(kConstants, kRY, R"({"period": 0.1, "from": 0.5, "to": 0.5})"), "param.value",
                  "/blocks/2/params/to");
  expect_rejected(mse_diagram(kConstants, kRY, R"({"period": 0.1, "from": 0.5, "to": 0.2})"), "param.value",
                  "/blocks/2/params/to");
  expect_rejected(mse_diagram(kConstants, kRY, R"({"period": 0.1, "offset": 0.2})"), "param.value",
                  "/blocks/2/params/offset");
  expect_rejected(mse_diagram(kConstants, kRY, R"({"from": 0})"), "param.missing", "/blocks/2/params/period");
}

}  // namespace
