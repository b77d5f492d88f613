// The example diagrams in diagrams/examples/ against their exact answers.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "support/test_util.h"

namespace blockflow::testing {
namespace {

std::string read(const std::string& relative) {
  std::ifstream in(std::string(BLOCKFLOW_SOURCE_DIR) + "/" + relative);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// tau y' = K u - y with u a unit step at t = 1: y = K (1 - exp(-(t - 1)/tau)). RK4 at 0.01 s
// has a global error of order (h/tau)^4 ~ 1e-8 here; the step switches on a major step.
TEST(Examples, FirstOrderLagMatchesTheExactResponse) {
  auto r = run_json(read("diagrams/examples/first_order_lag.json"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("y");
  const auto u = tr.column("u");
  ASSERT_EQ(tr.t.size(), 100u);  // 0, 0.05, ..., 4.95
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k];
    const double exact = t < 1.0 ? 0.0 : 2.0 * (1.0 - std::exp(-(t - 1.0) / 0.5));
    EXPECT_NEAR(y[k], exact, 1e-8) << "t = " << t;
    EXPECT_EQ(u[k], t < 1.0 ? 0.0 : 1.0);
  }
}

// The sampled PI loop is exactly discrete at its hits (the controller's output is held, the
// plant 1/(s + 1) is linear): y(k+1) = a y(k) + (1 - a) u(k) with a = exp(-T), and the
// controller's recurrence u(k) = u(k-1) + q0 e(k) + q1 e(k-1), iterated here independently of
// the blocks. RK4 at 0.01 s integrates the plant to about 1e-12 per period.
TEST(Examples, SampledPiLoopFollowsTheExactDiscreteRecurrence) {
  auto r = run_json(read("diagrams/examples/sampled_pi_loop.json"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("y");
  const auto u = tr.column("u");
  ASSERT_EQ(tr.t.size(), 100u);  // 0, 0.1, ..., 9.9
  const double T = 0.1, q0 = 2.1, q1 = -2.0, a = std::exp(-T);
  double yk = 0.0, u_prev = 0.0, e_prev = 0.0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double e = 1.0 - yk;
    const double uk = u_prev + q0 * e + q1 * e_prev;
    EXPECT_NEAR(y[k], yk, 1e-10) << "t = " << tr.t[k];
    EXPECT_NEAR(u[k], uk, 1e-9) << "t = " << tr.t[k];
    yk = a * yk + (1.0 - a) * uk;
    u_prev = uk;
    e_prev = e;
  }
  EXPECT_NEAR(y.back(), 1.0, 1e-2);  // the integral action removes the offset
}

TEST(Examples, TwoRateDiagramSamplesAndDelaysExactly) {
  auto r = run_json(read("diagrams/examples/two_rate_discrete.json"));
  const auto& fast = r.recorder.trace("fast_log");
  const auto& slow = r.recorder.trace("slow_log");
  ASSERT_EQ(fast.t.size(), 200u);
  ASSERT_EQ(slow.t.size(), 40u);
  for (std::size_t k = 0; k < fast.t.size(); ++k) {
    EXPECT_NEAR(fast.t[k], 0.01 * k, 1e-14);
    EXPECT_DOUBLE_EQ(fast.rows[k][0], std::sin(fast.t[k]));
  }
  EXPECT_EQ(slow.rows[0][0], 0.0);
  for (std::size_t n = 1; n < slow.t.size(); ++n) {
    EXPECT_NEAR(slow.t[n], 0.05 * n, 1e-14);
    EXPECT_NEAR(slow.rows[n][0], std::sin(0.05 * (n - 1)), 1e-15) << n;
  }
}

}  // namespace
}  // namespace blockflow::testing
