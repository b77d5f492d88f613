// The hand-written direct scheme (bench/baseline_direct.cpp, written from SPEC §S1-§S9 alone)
// against the reference run of an independent implementation (tests/data/reference_seed0.json):
// from the reference's initial weights, the first 700 steps of y, u, both identifiers' outputs
// and the active controllers' outputs agree to 1e-9. Its generator is the one the engine's
// network blocks document (docs/neural.md), checked here on known values.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "baseline_direct.h"

namespace blockflow::bench {
namespace {

nlohmann::json reference() {
  std::ifstream in(std::string(BLOCKFLOW_SOURCE_DIR) + "/tests/data/reference_seed0.json");
  return nlohmann::json::parse(in);
}

NetworkWeights weights(const nlohmann::json& net) {
  NetworkWeights w;
  for (double v : net.at("J")) w.J.push_back(v);
  for (const auto& row : net.at("B"))
    for (double v : row) w.B.push_back(v);
  for (const auto& row : net.at("C"))
    for (double v : row) w.C.push_back(v);
  return w;
}

TEST(DirectBaseline, matches_the_reference_run_for_700_steps) {
  const nlohmann::json ref = reference().at("direct");
  const nlohmann::json& p = ref.at("params");
  DirectSettings s;
  ASSERT_EQ(p.at("Ys").get<double>(), s.Ys);
  ASSERT_EQ(p.at("Ku").get<double>(), s.Ku);
  ASSERT_EQ(p.at("umax").get<double>(), s.umax);
  ASSERT_EQ(p.at("eta").get<double>(), s.eta);
  ASSERT_EQ(p.at("alpha").get<double>(), s.alpha);
  ASSERT_EQ(p.at("eta_x").get<double>(), s.eta_x);
  const nlohmann::json& steps = ref.at("first_steps");
  s.t_end = static_cast<double>(steps.size()) * s.Tm;
  DirectWeights w;
  for (int i = 0; i < 2; ++i) {
    w.id[i] = weights(ref.at("init").at("ID")[i]);
    w.fb[i] = weights(ref.at("init").at("FB")[i]);
    w.ff[i] = weights(ref.at("init").at("FF")[i]);
  }
  std::vector<DirectRow> rows(static_cast<std::size_t>(s.steps()));
  ASSERT_EQ(rows.size(), steps.size());
  run_direct_baseline(s, w, rows.data());
  double worst = 0.0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const nlohmann::json& want = steps[k];
    ASSERT_EQ(want.at("k").get<std::size_t>(), k);
    const DirectRow& got = rows[k];
    const std::pair<const char*, double> values[] = {{"y", got.y},         {"u", got.u},     {"yhat1", got.yhat1},
                                                     {"yhat2", got.yhat2}, {"nfb", got.nfb}, {"nff", got.nff}};
    for (const auto& [name, v] : values) {
      const double d = std::fabs(v - want.at(name).get<double>());
      worst = std::max(worst, d);
      ASSERT_LE(d, 1e-9) << name << " at step " << k << ": " << v << " against " << want.at(name).get<double>();
    }
  }
  std::printf("direct baseline: 700 steps, largest difference from the reference %.3g\n", worst);
}

// FNV-1a 64 of "a" and SplitMix64 from state 0 are published test values; the draw maps the top
// 53 bits to [lo, hi).
TEST(DirectBaseline, generator_is_fnv1a_and_splitmix64) {
  EXPECT_EQ(fnv1a64(""), 14695981039346656037ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  // seed ^ fnv1a64(stream) = 0: the first SplitMix64 output from state 0 is 0xe220a8397b1dcdaf.
  const std::uint64_t seed = fnv1a64("x");
  const NetworkWeights w = draw_weights(seed, "x", 1, 1, 1, {0.0, 1.0}, {0.0, 1.0}, {0.0, 1.0});
  EXPECT_EQ(w.J[0], static_cast<double>(0xe220a8397b1dcdafULL >> 11) * 0x1.0p-53);
  const DirectWeights d = direct_weights_from_seed(1);
  EXPECT_EQ(d.fb[0].B, d.fb[1].B);  // FB-2, FF-2 share FB-1's and FF-1's stream
  EXPECT_EQ(d.ff[0].C, d.ff[1].C);
  EXPECT_NE(d.id[0].J, d.id[1].J);
  for (double j : d.id[0].J) EXPECT_TRUE(j >= 0.9 && j < 0.999);
  for (double b : d.fb[0].B) EXPECT_TRUE(b >= -0.5 && b < 0.5);
}

}  // namespace
}  // namespace blockflow::bench

namespace blockflow::bench {
namespace {

// Evaluating only the active controller pair (the other's crisp weight is 0) changes nothing:
// the benchmark's shortcut variant computes the same numbers, bit for bit, over a whole run.
TEST(DirectBaseline, active_pair_only_gives_the_same_numbers) {
  DirectSettings both, active;
  active.active_pair_only = true;
  const DirectWeights w = direct_weights_from_seed(1);
  std::vector<DirectRow> a(static_cast<std::size_t>(both.steps())), b(a.size());
  const DirectMetrics ma = run_direct_baseline(both, w, a.data());
  const DirectMetrics mb = run_direct_baseline(active, w, b.data());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].u, b[k].u) << "step " << k;
    ASSERT_EQ(a[k].y, b[k].y) << "step " << k;
    ASSERT_EQ(a[k].nfb, b[k].nfb) << "step " << k;
    ASSERT_EQ(a[k].nff, b[k].nff) << "step " << k;
  }
  EXPECT_EQ(ma.mse_total, mb.mse_total);
}

}  // namespace
}  // namespace blockflow::bench
