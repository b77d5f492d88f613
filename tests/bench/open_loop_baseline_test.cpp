// The hand-written open loop (bench/baseline_open_loop.cpp) computes what the engine computes
// for diagrams/dc_motor_open_loop.json, so that benchmarking one against the other compares
// the same work. They differ only in round-off: the engine's RK4 step is (t_next - t) / n,
// the baseline's Tm / nsub.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "baseline_open_loop.h"
#include "engine_runs.h"

namespace blockflow::bench {
namespace {

TEST(OpenLoopBaseline, equals_the_engine_running_dc_motor_open_loop_json) {
  const LoadedDiagram d = load_diagram(source_dir() / "diagrams/dc_motor_open_loop.json");
  const OpenLoopSettings s;
  ASSERT_EQ(d.spec.simulation.t_end, s.t_end);
  ASSERT_EQ(d.spec.simulation.max_step, s.Tm / s.nsub);

  BufferObserver engine(s.periods());
  Simulator sim(*d.diagram, d.spec.simulation);
  sim.add_observer(&engine);
  sim.run();
  EXPECT_EQ(sim.steps(), s.periods() * s.nsub);

  std::vector<double> baseline(static_cast<std::size_t>(3 * s.periods()));
  run_open_loop_baseline(s, baseline.data());

  ASSERT_EQ(d.diagram->recorders().size(), 1u);
  ASSERT_EQ(d.diagram->recorders()[0].columns, (std::vector<std::string>{"theta_motor", "theta_load"}));
  const std::vector<double>& e = engine.rows(0);
  ASSERT_EQ(e.size(), baseline.size());
  double worst = 0.0, largest = 0.0;
  for (std::size_t i = 0; i < e.size(); i += 3) {
    ASSERT_EQ(e[i], baseline[i]) << "row " << i / 3;  // both t_k = the double nearest k Tm
    for (std::size_t c = 1; c < 3; ++c) {
      worst = std::max(worst, std::fabs(e[i + c] - baseline[i + c]));
      largest = std::max(largest, std::fabs(baseline[i + c]));
    }
  }
  // Round-off of 500 000 steps: measured 4e-11 rad on angles of up to 11 rad.
  EXPECT_LE(worst, 1e-10 * largest) << "largest |theta| " << largest;
  std::printf("open loop: %lld rows, largest |theta| %.6g rad, largest |engine - baseline| %.3g rad\n",
              s.periods(), largest, worst);
}

// The scalar variant does the same operations in the same order as the Vector3d one: equal to
// the bit over the whole run.
TEST(OpenLoopBaseline, scalar_variant_equals_the_eigen_one) {
  const OpenLoopSettings s;
  std::vector<double> eigen(static_cast<std::size_t>(3 * s.periods())), scalar(eigen.size());
  run_open_loop_baseline(s, eigen.data());
  run_open_loop_scalar_baseline(s, scalar.data());
  for (std::size_t i = 0; i < eigen.size(); ++i) ASSERT_EQ(eigen[i], scalar[i]) << "value " << i;
  EXPECT_GT(std::fabs(eigen[eigen.size() - 2]), 1.0);  // the motor moved
}

}  // namespace
}  // namespace blockflow::bench
