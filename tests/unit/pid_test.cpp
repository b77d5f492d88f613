#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "unit/block_test_util.h"

// The discrete parallel PID of SPEC §S12, with e(-1) = 0 and all states 0 at t = 0:
//   I(k) = I(k-1) + Tm e(k)
//   D(k) = a D(k-1) + (1 - a) (e(k) - e(k-1)) / Tm,   a = Nf / (Nf + Tm)
//   u(k) = Kp e(k) + Ki I(k) + Kd D(k), clipped to [lower, upper]; clamping anti-windup: when
//   the output is clipped and Ki e(k) pushes further into the limit, I(k) = I(k-1).
// Every expected sequence below is worked out by hand from these lines.

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

// `sources` (JSON objects, comma-separated) feed the pid `params` (block id "pid") through
// `wiring`; a scope records pid.u every 0.1 s over [0, 1): rows k = 0 ... 9 at t_k = 0.1 k.
std::string pid_diagram(const std::string& sources, const std::string& params, const std::string& wiring) {
  return diagram("[" + sources + R"(,
      {"id": "pid", "type": "pid", "params": )" + params + R"(},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                 "[" + wiring + R"(, {"from": "pid.u", "to": "log.u1"}])");
}

std::vector<double> run_u(const std::string& text) {
  auto r = run_json(text);
  const auto& tr = r.recorder.trace("log");
  EXPECT_EQ(tr.t.size(), 10u);
  for (std::size_t k = 0; k < tr.t.size(); ++k) EXPECT_NEAR(tr.t[k], 0.1 * static_cast<double>(k), 1e-12);
  return tr.column("pid.u");
}

void expect_sequence(const std::vector<double>& u, const std::vector<double>& want) {
  ASSERT_GE(u.size(), want.size());
  for (std::size_t k = 0; k < want.size(); ++k) EXPECT_NEAR(u[k], want[k], 1e-12) << "k = " << k;
}

// Kp 2, Ki 0.5, Kd 0.3, Nf 0.3, Tm 0.1: a = 0.3 / 0.4 = 0.75, 1 - a = 0.25 (Nf != Tm, so a
// swapped for 1 - a would show).
constexpr const char* kGains = R"({"Kp": 2, "Ki": 0.5, "Kd": 0.3, "Nf": 0.3, "period": 0.1})";

// Constant error e = r - y = 3 - 2 = 1 (a wrong sign of e would give the negated sequence):
//   k = 0: I = 0.1, D = 0.75 * 0 + 0.25 * (1 - 0) / 0.1 = 2.5,  u = 2 + 0.05 + 0.75       = 2.8
//   k = 1: I = 0.2, D = 0.75 * 2.5 = 1.875,                    u = 2 + 0.1  + 0.5625     = 2.6625
//   k = 2: I = 0.3, D = 1.40625,                               u = 2 + 0.15 + 0.421875   = 2.571875
//   k = 3: I = 0.4, D = 1.0546875,                             u = 2 + 0.2  + 0.31640625 = 2.51640625
// and in general I = 0.1 (k + 1), D = 2.5 * 0.75^k: u = 2 + 0.05 (k + 1) + 0.75 * 0.75^k.
TEST(Pid, ConstantErrorSequence) {
  const auto u = run_u(pid_diagram(R"({"id": "r", "type": "constant", "params": {"value": 3}},
                                      {"id": "y", "type": "constant", "params": {"value": 2}})",
                                   kGains,
                                   R"({"from": "r.y", "to": "pid.reference"}, {"from": "y.y", "to": "pid.measurement"})"));
  expect_sequence(u, {2.8, 2.6625, 2.571875, 2.51640625});
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double kk = static_cast<double>(k);
    EXPECT_NEAR(u[k], 2.0 + 0.05 * (kk + 1.0) + 0.75 * std::pow(0.75, kk), 1e-12) << "k = " << k;
  }
}

// Ramp error e(k) = 2 t_k - 0 = 0.2 k (reference = 2 * clock, measurement = 0), same gains:
//   I(k) = 0.1 * 0.2 * k (k + 1) / 2 = 0.01 k (k + 1);  (e(k) - e(k-1)) / Tm = 2 for k >= 1, 0 at k = 0
//   k = 0: e = 0,   I = 0,    D = 0,                         u = 0
//   k = 1: e = 0.2, I = 0.02, D = 0.75 * 0 + 0.25 * 2 = 0.5,  u = 0.4 + 0.01 + 0.15     = 0.56
//   k = 2: e = 0.4, I = 0.06, D = 0.375 + 0.5 = 0.875,        u = 0.8 + 0.03 + 0.2625   = 1.0925
//   k = 3: e = 0.6, I = 0.12, D = 0.65625 + 0.5 = 1.15625,    u = 1.2 + 0.06 + 0.346875 = 1.606875
// and in general D = 2 (1 - 0.75^k): u = 0.4 k + 0.005 k (k + 1) + 0.6 (1 - 0.75^k).
TEST(Pid, RampErrorSequence) {
  const auto u = run_u(pid_diagram(R"({"id": "clk", "type": "clock"},
                                      {"id": "r", "type": "gain", "params": {"k": 2}},
                                      {"id": "y", "type": "constant", "params": {"value": 0}})",
                                   kGains,
                                   R"({"from": "clk.y", "to": "r.u"}, {"from": "r.y", "to": "pid.reference"},
                                      {"from": "y.y", "to": "pid.measurement"})"));
  expect_sequence(u, {0.0, 0.56, 1.0925, 1.606875});
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double kk = static_cast<double>(k);
    EXPECT_NEAR(u[k], 0.4 * kk + 0.005 * kk * (kk + 1.0) + 0.6 * (1.0 - std::pow(0.75, kk)), 1e-12) << "k = " << k;
  }
}

// error_input: one input `error` = clock, e(k) = 0.1 k; Kp 1, Ki 2, Kd 0.05, Nf 0 (a = 0, the
// plain difference): I = 0.1 * 0.1 * k (k + 1) / 2 = 0.005 k (k + 1), D = 1 for k >= 1, 0 at k = 0:
//   u(k) = 0.1 k + 0.01 k (k + 1) + 0.05 [k >= 1]:  0, 0.17, 0.31, 0.47, ...
TEST(Pid, ErrorInputForm) {
  const auto u = run_u(pid_diagram(R"({"id": "clk", "type": "clock"})",
                                   R"({"Kp": 1, "Ki": 2, "Kd": 0.05, "period": 0.1, "error_input": true})",
                                   R"({"from": "clk.y", "to": "pid.error"})"));
  expect_sequence(u, {0.0, 0.17, 0.31, 0.47});
  for (std::size_t k = 1; k < u.size(); ++k) {
    const double kk = static_cast<double>(k);
    EXPECT_NEAR(u[k], 0.1 * kk + 0.01 * kk * (kk + 1.0) + 0.05, 1e-12) << "k = " << k;
  }
}

// With error_input the reference and measurement inputs do not exist, and without it `error`
// does not.
TEST(Pid, ErrorInputReplacesReferenceAndMeasurement) {
  expect_rejected(pid_diagram(R"({"id": "clk", "type": "clock"})", R"({"period": 0.1, "error_input": true})",
                              R"({"from": "clk.y", "to": "pid.reference"})"),
                  "connect.unknown_port", "/connections/0/to");
  expect_rejected(pid_diagram(R"({"id": "clk", "type": "clock"})", R"({"period": 0.1})",
                              R"({"from": "clk.y", "to": "pid.error"})"),
                  "connect.unknown_port", "/connections/0/to");
}

// Output limits: P only (Kp 10, Ki 0), e(k) = t_k - 0.5 = 0.1 k - 0.5, so 10 e = k - 5, clipped to
// [-2, 3]: -2, -2, -2, -2, -1, 0, 1, 2, 3, 3.
TEST(Pid, OutputLimitsClip) {
  const auto u = run_u(pid_diagram(R"({"id": "clk", "type": "clock"},
                                      {"id": "half", "type": "constant", "params": {"value": 0.5}},
                                      {"id": "e", "type": "sum", "params": {"signs": "+-"}})",
                                   R"({"Kp": 10, "period": 0.1, "lower": -2, "upper": 3, "error_input": true})",
                                   R"({"from": "clk.y", "to": "e.u1"}, {"from": "half.y", "to": "e.u2"},
                                      {"from": "e.y", "to": "pid.error"})"));
  expect_sequence(u, {-2, -2, -2, -2, -1, 0, 1, 2, 3, 3});
}

// An error made of two steps (at 0.25 and 0.55, between the hits): e = 0.5 for k = 0..2, 2 for
// k = 3..5, -0.5 for k = 6..9, scaled by `sign`.
std::string stepped_error(double sign, const std::string& pid_params) {
  auto num = [](double v) { return std::to_string(v); };
  return pid_diagram(R"({"id": "s1", "type": "step", "params": {"time": 0.25, "before": )" + num(0.5 * sign) +
                         R"(, "after": )" + num(2.0 * sign) + R"(}},
                        {"id": "s2", "type": "step", "params": {"time": 0.55, "before": 0, "after": )" +
                         num(-2.5 * sign) + R"(}},
                        {"id": "e", "type": "sum"})",
                     pid_params,
                     R"({"from": "s1.y", "to": "e.u1"}, {"from": "s2.y", "to": "e.u2"}, {"from": "e.y", "to": "pid.error"})");
}

// Clamping. Kp 1, Ki 2, Tm 0.1, upper 1, on the stepped error:
//   k = 0..2 (e = 0.5): I = 0.05, 0.10, 0.15;  u = 0.5 + 2 I = 0.6, 0.7, 0.8 (inside the limit)
//   k = 3 (e = 2): integrating would give I = 0.35, u = 2 + 0.7 = 2.7 > 1 with Ki e > 0: the
//          integral holds at 0.15, u = 2 + 0.3 = 2.3, clipped to 1
//   k = 4, 5: the same: I = 0.15, u = 1
//   k = 6 (e = -0.5): the error reverses: I = 0.15 - 0.05 = 0.10, u = -0.5 + 0.2 = -0.3
//   k = 7, 8, 9: I = 0.05, 0, -0.05; u = -0.4, -0.5, -0.6
// Without anti-windup I would reach 0.75 at k = 5 and u(6) would be -0.5 + 2 * 0.7 = 0.9.
TEST(Pid, ClampingHoldsTheIntegralWhileClippedAndResumesOnReversal) {
  const auto u = run_u(stepped_error(1.0, R"({"Kp": 1, "Ki": 2, "period": 0.1, "upper": 1, "error_input": true})"));
  expect_sequence(u, {0.6, 0.7, 0.8, 1, 1, 1, -0.3, -0.4, -0.5, -0.6});
}

// The mirror image at the lower limit (error and limit negated, no upper limit): u negated.
TEST(Pid, ClampingAtTheLowerLimit) {
  const auto u = run_u(stepped_error(-1.0, R"({"Kp": 1, "Ki": 2, "period": 0.1, "lower": -1, "error_input": true})"));
  expect_sequence(u, {-0.6, -0.7, -0.8, -1, -1, -1, 0.3, 0.4, 0.5, 0.6});
}

// Clipped at the upper limit while the error is negative: the integral keeps integrating (it
// pulls away from the limit). Kp 1, Ki 1, Kd 0.1, Nf 0, Tm 0.1, upper 1, lower -10; e = -2 for
// k = 0, 1 and -0.1 from k = 2 (a step at 0.15):
//   k = 0: I = -0.2,  D = (-2 - 0) / 0.1 = -20,  u = -2 - 0.2 - 2     = -4.2
//   k = 1: I = -0.4,  D = 0,                     u = -2 - 0.4         = -2.4
//   k = 2: I = -0.41, D = (-0.1 + 2) / 0.1 = 19, u = -0.1 - 0.41 + 1.9 = 1.39 > 1, but Ki e < 0:
//          no clamping, I = -0.41; u clipped to 1
//   k = 3: I = -0.42, D = 0,                     u = -0.1 - 0.42      = -0.52
//   k = 4: I = -0.43,                            u = -0.53
// (Had the integral been held at k = 2, u(3) would be -0.51.)
TEST(Pid, ClippedButErrorPullingBackKeepsIntegrating) {
  const auto u = run_u(pid_diagram(R"({"id": "e", "type": "step", "params": {"time": 0.15, "before": -2, "after": -0.1}})",
                                   R"({"Kp": 1, "Ki": 1, "Kd": 0.1, "period": 0.1, "lower": -10, "upper": 1,
                                       "error_input": true})",
                                   R"({"from": "e.y", "to": "pid.error"})"));
  expect_sequence(u, {-4.2, -2.4, 1.0, -0.52, -0.53});
}

TEST(Pid, RejectsBadParameters) {
  auto with = [](const char* params) {
    return pid_diagram(R"({"id": "e", "type": "constant"})", params, R"({"from": "e.y", "to": "pid.error"})");
  };
  // blocks: 0 = e, 1 = pid
  expect_rejected(with(R"({"period": 0.1, "lower": 2, "upper": 1, "error_input": true})"), "param.value",
                  "/blocks/1/params/upper");
  expect_rejected(with(R"({"period": 0.1, "offset": 0.1, "error_input": true})"), "param.value",
                  "/blocks/1/params/offset");
  expect_rejected(with(R"({"period": 0, "error_input": true})"), "param.type", "/blocks/1/params/period");
  expect_rejected(with(R"({"period": 0.1, "Nf": -0.01, "error_input": true})"), "param.type", "/blocks/1/params/Nf");
  expect_rejected(with(R"({"error_input": true})"), "param.missing", "/blocks/1/params/period");
}

}  // namespace

namespace blockflow::testing {
namespace {
// Regression: Kp 1, Ki 1, Tm 0.1, upper 1.25, constant error 1. By hand: I = 0.1, u = 1.1;
// I = 0.2, u = 1.2; then the candidate I = 0.3 gives 1.3 > 1.25, so u = 1.25 and I stays 0.2,
// and so on: the output must sit at the limit, not at 1.2 below it (which recomputing u from
// the held integral gave).
TEST(Pid, ClampedOutputSitsAtTheLimit) {
  auto r = run_json(R"({"blockflow": 1, "simulation": {"t_end": 0.6},
    "blocks": [{"id": "e", "type": "constant", "params": {"value": 1}},
               {"id": "pid", "type": "pid", "params": {"Kp": 1, "Ki": 1, "period": 0.1, "upper": 1.25, "error_input": true}},
               {"id": "log", "type": "scope", "params": {"period": 0.1}}],
    "connections": [{"from": "e.y", "to": "pid.error"}, {"from": "pid.u", "to": "log.u1"}]})");
  const auto u = r.recorder.trace("log").column("pid.u");
  ASSERT_EQ(u.size(), 6u);
  EXPECT_NEAR(u[0], 1.1, 1e-15);
  EXPECT_NEAR(u[1], 1.2, 1e-15);
  for (std::size_t k = 2; k < u.size(); ++k) EXPECT_EQ(u[k], 1.25) << k;
}
}  // namespace
}  // namespace blockflow::testing
