// transfer_function and discrete_transfer_function against closed forms: step responses of
// first- and second-order systems (analytic), and difference equations worked by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::rejection;
using blockflow::testing::run_json;

// constant `value` -> transfer_function `params` -> scope every 0.1 s, rk4 at 0.01 s for 1 s.
std::string drive(const char* value, const std::string& params, const char* type = "transfer_function",
                  const char* simulation = R"({"t_end": 1.0, "solver": "rk4", "max_step": 0.01})") {
  return diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": )" +
                     std::string(value) + R"(}},
      {"id": "tf", "type": ")" + type + R"(", "params": )" +
                     params + R"(},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                 R"([{"from": "c.y", "to": "tf.u"}, {"from": "tf.y", "to": "log.u1"}])", simulation);
}

// 2 / (0.5 s + 1), u = 3: y = 6 (1 - exp(-t / 0.5)). rk4's local error at h/tau = 0.02 is
// ~(0.02)^5/120 = 2.7e-11 of the state per step: under 1e-7 over 100 steps of a 6-unit state.
TEST(TransferFunction, FirstOrderLagMatchesTheExponential) {
  auto r = run_json(drive("3", R"({"num": [2], "den": [0.5, 1]})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("tf.y");
  ASSERT_EQ(y.size(), 10u);
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_NEAR(y[k], 6.0 * (1.0 - std::exp(-tr.t[k] / 0.5)), 1e-7) << tr.t[k];
}

// w^2 / (s^2 + 2 z w s + w^2), w = 4, z = 0.25, unit step: the underdamped response
// 1 - exp(-z w t) (cos(wd t) + z / sqrt(1 - z^2) sin(wd t)), wd = w sqrt(1 - z^2). Leading
// zeros of num are ignored ([0, 0, 16] is 16). rk4 at w h = 0.04: ~(0.04)^5/120 = 8.5e-10 per
// step, under 1e-6 over 100 steps.
TEST(TransferFunction, SecondOrderStepResponse) {
  auto r = run_json(drive("1", R"({"num": [0, 0, 16], "den": [1, 2, 16]})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("tf.y");
  const double w = 4.0, z = 0.25, wd = w * std::sqrt(1.0 - z * z);
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = tr.t[k];
    const double exact = 1.0 - std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1.0 - z * z) * std::sin(wd * t));
    EXPECT_NEAR(y[k], exact, 1e-6) << "t = " << t;
  }
}

// (s + 2) / (s + 1) = 1 + 1 / (s + 1): y = 2 - exp(-t) for a unit step, y(0) = 1 through D.
TEST(TransferFunction, EqualDegreesFeedThrough) {
  auto r = run_json(drive("1", R"({"num": [1, 2], "den": [1, 1]})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("tf.y");
  EXPECT_EQ(y[0], 1.0);
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_NEAR(y[k], 2.0 - std::exp(-tr.t[k]), 1e-9) << tr.t[k];
}

// A strictly proper one breaks a loop: 1/s fed u = 1 - y gives y' = 1 - y, y = 1 - exp(-t).
// With equal degrees the same loop is algebraic.
std::string loop(const std::string& params) {
  return diagram(R"([
      {"id": "one", "type": "constant", "params": {"value": 1}},
      {"id": "e", "type": "sum", "params": {"signs": "+-"}},
      {"id": "tf", "type": "transfer_function", "params": )" +
                     params + R"(},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                 R"([{"from": "one.y", "to": "e.u1"}, {"from": "tf.y", "to": "e.u2"}, {"from": "e.y", "to": "tf.u"},
                     {"from": "tf.y", "to": "log.u1"}])");
}

TEST(TransferFunction, StrictlyProperClosesALoop) {
  auto r = run_json(loop(R"({"num": [1], "den": [1, 0]})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("tf.y");
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_NEAR(y[k], 1.0 - std::exp(-tr.t[k]), 1e-9) << tr.t[k];
}

TEST(TransferFunction, EqualDegreesMakeTheLoopAlgebraic) {
  const auto diags = rejection(loop(R"({"num": [1, 0], "den": [1, 1]})"));
  ASSERT_FALSE(diags.empty());
  EXPECT_EQ(diags[0].id, "algebraic_loop") << diags[0].format();
}

TEST(TransferFunction, RejectsImproperAndZeroLeadingDenominator) {
  std::string m = expect_rejected(drive("1", R"({"num": [1, 0, 0], "den": [1, 1]})"), "param.value", "/blocks/1/params/num");
  EXPECT_NE(m.find("proper"), std::string::npos) << m;
  m = expect_rejected(drive("1", R"({"num": [1], "den": [0, 1]})"), "param.value", "/blocks/1/params/den");
  EXPECT_NE(m.find("nonzero leading coefficient"), std::string::npos) << m;
  m = expect_rejected(drive("1", R"({"num": [1], "den": [1e-320, 1]})"), "param.value", "/blocks/1/params/den");
  EXPECT_NE(m.find("overflows"), std::string::npos) << m;
  m = expect_rejected(drive("1", R"({"num": [1e308], "den": [0.5]})"), "param.value", "/blocks/1/params/num");
  EXPECT_NE(m.find("too large"), std::string::npos) << m;
}

// A static gain (den of degree 0) has no state: y = 3/2 u.
TEST(TransferFunction, DegreeZeroIsAGain) {
  auto r = run_json(drive("4", R"({"num": [3], "den": [2]})"));
  for (double y : r.recorder.trace("log").column("tf.y")) EXPECT_EQ(y, 6.0);
}

// Discrete: 1 / (z - 0.5) at 0.1 s, u = 1 from t = 0: y_k = 0.5 y_(k-1) + u_(k-1), y_0 = 0,
// so y_k = 2 (1 - 0.5^k): 0, 1, 1.5, 1.75, ... (each exactly representable).
TEST(DiscreteTransferFunction, FirstOrderDifferenceEquation) {
  auto r = run_json(drive("1", R"({"num": [1], "den": [1, -0.5], "period": 0.1})", "discrete_transfer_function"));
  const auto y = r.recorder.trace("log").column("tf.y");
  ASSERT_EQ(y.size(), 10u);
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_EQ(y[k], 2.0 * (1.0 - std::pow(0.5, static_cast<double>(k)))) << k;
}

// (z^2 + 0.5 z) / (z^2 - 0.25), u = 1: y_k = 0.25 y_(k-2) + u_k + 0.5 u_(k-1), with y and u
// zero before k = 0: 1, 1.5, 1.75, 1.875, 1.9375, ... = 2 - 2^-k (by hand: y0 = 1,
// y1 = 1 + 0.5 = 1.5, y2 = 0.25 + 1.5 = 1.75, y3 = 0.375 + 1.5 = 1.875).
TEST(DiscreteTransferFunction, SecondOrderWithFeedthroughByHand) {
  auto r = run_json(
      drive("1", R"({"num": [1, 0.5, 0], "den": [1, 0, -0.25], "period": 0.1})", "discrete_transfer_function"));
  const auto y = r.recorder.trace("log").column("tf.y");
  ASSERT_EQ(y.size(), 10u);
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_EQ(y[k], 2.0 - std::pow(0.5, static_cast<double>(k))) << k;
}

// The output is held between hits and 0 before the first (offset 0.05 s, seen by a 0.025 s scope).
TEST(DiscreteTransferFunction, HeldBetweenHitsAndZeroBeforeTheFirst) {
  const std::string d = diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": 1}},
      {"id": "tf", "type": "discrete_transfer_function", "params": {"num": [1, 0], "den": [1, -0.5], "period": 0.1, "offset": 0.05}},
      {"id": "log", "type": "scope", "params": {"period": 0.025}}])",
                                R"([{"from": "c.y", "to": "tf.u"}, {"from": "tf.y", "to": "log.u1"}])",
                                R"({"t_end": 0.3, "solver": "rk4", "max_step": 0.01})");
  auto r = run_json(d);
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("tf.y");
  // z / (z - 0.5): y_k = 0.5 y_(k-1) + u_k: 1 at 0.05, 1.5 at 0.15, 1.75 at 0.25.
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double t = tr.t[k];
    const double expected = t < 0.05 - 1e-12 ? 0.0 : t < 0.15 - 1e-12 ? 1.0 : t < 0.25 - 1e-12 ? 1.5 : 1.75;
    EXPECT_EQ(y[k], expected) << "t = " << t;
  }
}

TEST(DiscreteTransferFunction, RejectsANonCausalOne) {
  const std::string m = expect_rejected(
      drive("1", R"({"num": [1, 0], "den": [1], "period": 0.1})", "discrete_transfer_function"), "param.value",
      "/blocks/1/params/num");
  EXPECT_NE(m.find("degree 1"), std::string::npos) << m;
}

// The linear dc_motor (defaults, no load) is theta / e = Ki / (La Jm s^3 + (La Bm + Ra Jm) s^2 +
// (Ra Bm + Ki Kb) s): the same system in another realisation (physical states against the
// companion form). Driven by one sine, the two angles agree to round-off, far below the
// solver's own error (both take the same rk4 steps, whose error is common to both).
TEST(TransferFunction, AgreesWithTheDcMotorItRealises) {
  const double La = 0.055, Ra = 7.56, Kb = 3.475, Ki = 3.475, Jm = 0.068, Bm = 0.03475;  // blocks.md defaults
  char den[200];
  std::snprintf(den, sizeof den, "[%.17g, %.17g, %.17g, 0]", La * Jm, La * Bm + Ra * Jm, Ra * Bm + Ki * Kb);
  const std::string d = diagram(R"([
      {"id": "v", "type": "sine", "params": {"amplitude": 20, "frequency": 1}},
      {"id": "motor", "type": "dc_motor"},
      {"id": "tf", "type": "transfer_function", "params": {"num": [3.475], "den": )" +
                                    std::string(den) + R"(}},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                                R"([{"from": "v.y", "to": "motor.voltage"}, {"from": "v.y", "to": "tf.u"},
                                    {"from": "motor.theta", "to": "log.u1"}, {"from": "tf.y", "to": "log.u2"}])",
                                R"({"t_end": 5, "solver": "rk4", "max_step": 0.001})");
  auto r = run_json(d);
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.t.size(), 50u);
  for (std::size_t k = 0; k < tr.t.size(); ++k) EXPECT_NEAR(tr.rows[k][0], tr.rows[k][1], 1e-11) << "t = " << tr.t[k];
  EXPECT_GT(tr.rows.back()[0], 4.0);  // the angle has moved: not a comparison of zeros
}

}  // namespace
