#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "unit/block_test_util.h"

// Gear backlash, the play operator of SPEC §S2 (Baruch et al. 2005, eqs. 17-18 corrected):
//   up = m (u - CR), dn = m (u - CL);  up > y_prev: y = up, mode +1;
//   dn < y_prev: y = dn, mode -1;  otherwise y = y_prev, mode 0 -- except that a gear that has
//   not moved but is still on the edge it was engaged on keeps its mode (the tie rule).
// With m = 1 it is Simulink's Backlash block with dead-band width CR - CL.

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

// The play operator, written out again for the test: replayed along the sequence of inputs the
// block saw (one per major step), it gives the output and the mode at each of them.
struct Replayed {
  std::vector<double> y, mode;
};
Replayed replay_play(const std::vector<double>& u, double m, double CR, double CL, double initial) {
  Replayed r;
  double memory = initial, last_mode = 0.0;
  for (double uk : u) {
    double mode = 0.0;
    if (m * (uk - CR) > memory) {  // the driving side pushes the load up
      memory = m * (uk - CR);
      mode = 1.0;
    } else if (m * (uk - CL) < memory) {  // ... or down
      memory = m * (uk - CL);
      mode = -1.0;
    } else if ((last_mode > 0 && m * (uk - CR) == memory) || (last_mode < 0 && m * (uk - CL) == memory)) {
      mode = last_mode;  // not moved, still against the same edge
    }
    r.y.push_back(memory);
    r.mode.push_back(mode);
    last_mode = mode;
  }
  return r;
}

// u = 4 + t or 5 - t (a constant and the clock through a sum) -> backlash `params` -> a scope at
// every major step (rk4 steps of 0.01 s over 3 s).
std::string ramp(const char* start, const char* signs, const std::string& params) {
  return diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": )" +
                     std::string(start) + R"(}},
      {"id": "clk", "type": "clock"},
      {"id": "u", "type": "sum", "params": {"signs": ")" +
                     signs + R"("}},
      {"id": "b", "type": "backlash", "params": )" +
                     params + R"(},
      {"id": "log", "type": "scope"}])",
                 R"([{"from": "c.y", "to": "u.u1"}, {"from": "clk.y", "to": "u.u2"}, {"from": "u.y", "to": "b.u"},
                     {"from": "u.y", "to": "log.u1"}, {"from": "b.y", "to": "log.u2"}, {"from": "b.mode", "to": "log.u3"}])",
                 R"({"t_end": 3, "solver": "rk4", "max_step": 0.01})");
}

constexpr const char* kSimulinkExample = R"({"m": 1, "CR": 1, "CL": -1, "initial": 5})";

// Simulink's documented example: dead-band width 2 (CR = 1, CL = -1), initial output 5. Going
// up from u = 4: the band around y = 5 is [4, 6], so y = 5 for 4 <= u <= 6, then the driving
// side engages: y = u - 1 for u > 6 (mode +1).
TEST(Backlash, SimulinkExampleGoingUp) {
  auto r = run_json(ramp("4", "++", kSimulinkExample));
  const auto& tr = r.recorder.trace("log");
  const auto u = tr.column("u.y"), y = tr.column("b.y"), mode = tr.column("b.mode");
  ASSERT_GE(u.size(), 300u);
  ASSERT_NEAR(u.back(), 7.0, 1e-12);
  int held = 0, engaged = 0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    ASSERT_NEAR(u[k], 4.0 + tr.t[k], 1e-12);
    if (u[k] <= 6.0) {
      EXPECT_EQ(y[k], 5.0) << "u = " << u[k];
      if (u[k] < 6.0 - 1e-9) {
        EXPECT_EQ(mode[k], 0.0) << "u = " << u[k];
      }
      ++held;
    } else {
      EXPECT_NEAR(y[k], u[k] - 1.0, 1e-12) << "u = " << u[k];
      if (u[k] > 6.0 + 1e-9) {
        EXPECT_EQ(mode[k], 1.0) << "u = " << u[k];
      }
      ++engaged;
    }
  }
  EXPECT_GE(held, 200);
  EXPECT_GE(engaged, 99);
}

// The same block going down from u = 5: y = 5 while u >= 4, then y = u + 1 for u < 4 (mode -1).
TEST(Backlash, SimulinkExampleGoingDown) {
  auto r = run_json(ramp("5", "+-", kSimulinkExample));
  const auto& tr = r.recorder.trace("log");
  const auto u = tr.column("u.y"), y = tr.column("b.y"), mode = tr.column("b.mode");
  ASSERT_NEAR(u.back(), 2.0, 1e-12);
  int held = 0, engaged = 0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    ASSERT_NEAR(u[k], 5.0 - tr.t[k], 1e-12);
    if (u[k] >= 4.0) {
      EXPECT_EQ(y[k], 5.0) << "u = " << u[k];
      if (u[k] > 4.0 + 1e-9) {
        EXPECT_EQ(mode[k], 0.0) << "u = " << u[k];
      }
      ++held;
    } else {
      EXPECT_NEAR(y[k], u[k] + 1.0, 1e-12) << "u = " << u[k];
      if (u[k] < 4.0 - 1e-9) {
        EXPECT_EQ(mode[k], -1.0) << "u = " << u[k];
      }
      ++engaged;
    }
  }
  EXPECT_GE(held, 100);
  EXPECT_GE(engaged, 199);
}

// Eqs. (17)-(18) with slope m = 2 and an asymmetric band CR = 0.3, CL = -0.1, initial 0.05, on
// u = sin(2 t) recorded at every major step (the steps at which the block updates its memory).
// The recorded (y, mode) must equal the play operator replayed in the test on the recorded u.
// u sweeps [-1, 1] back and forth, so the output engages up, holds, engages down, many times.
TEST(Backlash, PlayOperatorWithSlopeAndAsymmetricBand) {
  auto r = run_json(diagram(R"([
      {"id": "src", "type": "sine", "params": {"amplitude": 1, "frequency": 2}},
      {"id": "b", "type": "backlash", "params": {"m": 2, "CR": 0.3, "CL": -0.1, "initial": 0.05}},
      {"id": "log", "type": "scope"}])",
                            R"([{"from": "src.y", "to": "b.u"}, {"from": "src.y", "to": "log.u1"},
                                {"from": "b.y", "to": "log.u2"}, {"from": "b.mode", "to": "log.u3"}])",
                            R"({"t_end": 10, "solver": "rk4", "max_step": 0.01})"));
  const auto& tr = r.recorder.trace("log");
  const auto u = tr.column("src.y"), y = tr.column("b.y"), mode = tr.column("b.mode");
  ASSERT_EQ(u.size(), 1001u);  // t = 0, 0.01, ..., 10
  const Replayed want = replay_play(u, 2.0, 0.3, -0.1, 0.05);
  int up = 0, down = 0, held = 0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    EXPECT_NEAR(y[k], want.y[k], 1e-15) << "t = " << tr.t[k];
    EXPECT_EQ(mode[k], want.mode[k]) << "t = " << tr.t[k];
    up += want.mode[k] > 0;
    down += want.mode[k] < 0;
    held += want.mode[k] == 0;
  }
  // Every branch is exercised: the band is (CR - CL) = 0.4 wide in u, the sweep is 2.
  EXPECT_GT(up, 100);
  EXPECT_GT(down, 100);
  EXPECT_GT(held, 50);
  // Spot values of the law itself: the output ranges over m (1 - CR) = 1.4 at the top and
  // m (-1 - CL) = -1.8 at the bottom.
  EXPECT_NEAR(*std::max_element(y.begin(), y.end()), 1.4, 1e-3);
  EXPECT_NEAR(*std::min_element(y.begin(), y.end()), -1.8, 1e-3);
  // At t = 0: u = 0, up = -0.6 < 0.05 < dn = 0.2: held at the initial output.
  EXPECT_EQ(y[0], 0.05);
  EXPECT_EQ(mode[0], 0.0);
}

// A reversal inside the band: m = 1, CR = 0.5, CL = -0.5, initial -0.5 (engaged at the start),
// u = 0.4 - 0.4 cos t (a sine with bias 0.4, amplitude 0.4, phase -pi/2) over 0 <= t <= 8.
// Up to t = pi the load follows, y = u - 0.5, up to 0.3; then u turns back down to 0 and up
// again to 0.4 - 0.4 cos 8 = 0.458. While it does, dn = u + 0.5 >= 0.5 > 0.3 and
// up = u - 0.5 < 0.3 (u never exceeds its peak 0.8 again), so y stays at its peak value with
// mode 0 through both turns.
TEST(Backlash, ReversalInsideTheBandHoldsTheOutput) {
  auto r = run_json(diagram(R"([
      {"id": "src", "type": "sine", "params": {"amplitude": 0.4, "bias": 0.4, "frequency": 1, "phase": -1.5707963267948966}},
      {"id": "b", "type": "backlash", "params": {"m": 1, "CR": 0.5, "CL": -0.5, "initial": -0.5}},
      {"id": "log", "type": "scope"}])",
                            R"([{"from": "src.y", "to": "b.u"}, {"from": "src.y", "to": "log.u1"},
                                {"from": "b.y", "to": "log.u2"}, {"from": "b.mode", "to": "log.u3"}])",
                            R"({"t_end": 8, "solver": "rk4", "max_step": 0.01})"));
  const auto& tr = r.recorder.trace("log");
  const auto u = tr.column("src.y"), y = tr.column("b.y"), mode = tr.column("b.mode");
  // The peak of u among the samples (just at t = pi).
  const std::size_t peak = static_cast<std::size_t>(std::max_element(u.begin(), u.end()) - u.begin());
  ASSERT_NEAR(tr.t[peak], 3.14159, 0.006);
  ASSERT_NEAR(u[peak], 0.8, 1e-4);
  // Engaged on the way up (t = 0 itself: up = -0.5 is not above -0.5, so mode 0 there).
  EXPECT_EQ(mode[0], 0.0);
  for (std::size_t k = 1; k <= peak; ++k) {
    EXPECT_NEAR(y[k], u[k] - 0.5, 1e-15) << "t = " << tr.t[k];
    EXPECT_EQ(mode[k], 1.0) << "t = " << tr.t[k];
  }
  // Held through the turn at the top (t = pi), the bottom (t = 2 pi) and the rise after it.
  const double hold = u[peak] - 0.5;
  double u_min = u[peak];
  for (std::size_t k = peak + 1; k < u.size(); ++k) {
    EXPECT_EQ(y[k], hold) << "t = " << tr.t[k];
    EXPECT_EQ(mode[k], 0.0) << "t = " << tr.t[k];
    u_min = std::min(u_min, u[k]);
  }
  EXPECT_LT(u_min, 1e-4);                     // u did go back down to ~0 ...
  EXPECT_NEAR(u.back(), 0.4 - 0.4 * std::cos(8.0), 1e-12);  // ... and up again
}

// The result does not depend on the control period. The motor is driven by a continuous
// 20 sin 5t voltage (no hold in the motor path), rk4 with max_step 0.001; the backlash (CR 0.2,
// CL -0.2) acts on its angle, which swings by about +-1.1 rad, so the gear crosses its dead band
// every half period. A zero_order_hold of the load angle at period P adds hits at P: with
// P = 0.01 the solver takes 10 steps of 1 ms between hits, with P = 0.001 one step from hit to
// hit. The same 1 ms steps either way, so the load angle at the common times (multiples of
// 0.01, recorded by a scope at 0.01) agrees to rounding: 1e-12, not bitwise, because the
// sub-step times are computed differently (t + h inside an interval, k * 0.001 at hits).
std::string motor_gear(const char* P, bool every_step) {
  return diagram(R"([
      {"id": "v", "type": "sine", "params": {"amplitude": 20, "frequency": 5}},
      {"id": "motor", "type": "dc_motor"},
      {"id": "gear", "type": "backlash", "params": {"m": 1, "CR": 0.2, "CL": -0.2, "initial": 0}},
      {"id": "hold", "type": "zero_order_hold", "params": {"period": )" +
                     std::string(P) + R"(}},
      {"id": "log", "type": "scope", "params": )" +
                     std::string(every_step ? "{}" : R"({"period": 0.01})") + R"(}])",
                 R"([{"from": "v.y", "to": "motor.voltage"}, {"from": "motor.theta", "to": "gear.u"},
                     {"from": "gear.y", "to": "hold.u"}, {"from": "motor.theta", "to": "log.u1"},
                     {"from": "gear.y", "to": "log.u2"}, {"from": "gear.mode", "to": "log.u3"},
                     {"from": "hold.y", "to": "log.u4"}])",
                 R"({"t_end": 5, "solver": "rk4", "max_step": 0.001})");
}

TEST(Backlash, IndependentOfTheControlPeriod) {
  auto slow = run_json(motor_gear("0.01", false));
  auto fast = run_json(motor_gear("0.001", false));
  const auto& a = slow.recorder.trace("log");
  const auto& b = fast.recorder.trace("log");
  ASSERT_EQ(a.t.size(), 500u);
  ASSERT_EQ(b.t.size(), 500u);
  const auto ya = a.column("gear.y"), yb = b.column("gear.y");
  const auto ma = a.column("gear.mode");
  int switches = 0;
  for (std::size_t k = 0; k < ya.size(); ++k) {
    EXPECT_NEAR(a.t[k], b.t[k], 1e-12);
    EXPECT_NEAR(ya[k], yb[k], 1e-12) << "t = " << a.t[k];
    if (k > 0) switches += ma[k] != ma[k - 1];
  }
  // ~8 turns of the motor in 5 s, each engaged -> held -> engaged the other way: ~16 switches.
  EXPECT_GT(switches, 10);
}

// Between the 0.01 s ticks the memory follows the motor at the solver's 1 ms steps: recorded at
// every major step (P = 0.01), the load angle is the play operator applied to the motor angle
// at every 1 ms step, not only at the ticks.
TEST(Backlash, MemoryFollowsEverySolverStep) {
  auto r = run_json(motor_gear("0.01", true));
  const auto& tr = r.recorder.trace("log");
  const auto u = tr.column("motor.theta"), y = tr.column("gear.y"), mode = tr.column("gear.mode");
  ASSERT_EQ(u.size(), 5001u);  // t = 0, 0.001, ..., 5
  const Replayed want = replay_play(u, 1.0, 0.2, -0.2, 0.0);
  for (std::size_t k = 0; k < u.size(); ++k) {
    ASSERT_NEAR(y[k], want.y[k], 1e-15) << "t = " << tr.t[k];
    ASSERT_EQ(mode[k], want.mode[k]) << "t = " << tr.t[k];
  }
  // The comparison can tell this from a memory written only at the 0.01 s ticks: then, inside
  // a tick interval, the output is the operator against the tick's memory, which differs from
  // the above wherever the motor reverses between two ticks: there the held output should stay
  // at the peak, but the tick-only memory lets it follow the motor back (theta'' ~ 1.1 * 5^2
  // rad/s^2 at a turn: ~3e-4 rad within 5 ms). Replayed that way, the outputs must differ.
  double gap = 0.0, memory = 0.0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    double yk = memory;
    if (u[k] - 0.2 > memory) yk = u[k] - 0.2;
    else if (u[k] + 0.2 < memory) yk = u[k] + 0.2;
    if (k % 10 == 0) memory = yk;  // written at the ticks only
    gap = std::max(gap, std::fabs(yk - want.y[k]));
  }
  EXPECT_GT(gap, 1e-5);
}

// The tie rule: u = min(t, 2) drives a band CR = 0.5, CL = -0.5 from y_prev = 0. From t = 0.5 the
// gear is engaged moving up (y = u - 0.5, mode +1); from t = 2 the driving side stops exactly
// there (u = 2 at every step), still pressing on the edge: y stays 1.5 and mode stays +1. Without
// the tie rule the mode would drop to 0 at the first step without motion.
TEST(Backlash, StaysEngagedWhenTheDrivingSideStopsOnTheEdge) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "u", "type": "saturation", "params": {"lower": -10, "upper": 2}},
      {"id": "b", "type": "backlash", "params": {"m": 1, "CR": 0.5, "CL": -0.5, "initial": 0}},
      {"id": "log", "type": "scope"}])",
                            R"([{"from": "clk.y", "to": "u.u"}, {"from": "u.y", "to": "b.u"}, {"from": "u.y", "to": "log.u1"},
                                {"from": "b.y", "to": "log.u2"}, {"from": "b.mode", "to": "log.u3"}])",
                            R"({"t_end": 4, "solver": "rk4", "max_step": 0.01})"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("b.y"), mode = tr.column("b.mode");
  int on_edge = 0;
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    const double t = tr.t[k];
    if (t < 0.5 - 1e-9) {
      EXPECT_EQ(y[k], 0.0) << "t = " << t;
      EXPECT_EQ(mode[k], 0.0) << "t = " << t;
    } else if (t > 0.5 + 1e-9 && t < 2.0 - 1e-9) {
      EXPECT_NEAR(y[k], t - 0.5, 1e-12) << "t = " << t;
      EXPECT_EQ(mode[k], 1.0) << "t = " << t;
    } else if (t > 2.0 + 1e-9) {
      EXPECT_EQ(y[k], 1.5) << "t = " << t;
      EXPECT_EQ(mode[k], 1.0) << "t = " << t;
      ++on_edge;
    }
  }
  EXPECT_GT(on_edge, 190);
}

// A motor that drives its load through the gear (JL, TL set, the gear's mode fed back as the
// engagement): under a constant 12 V the motor engages at once and keeps pushing the load up,
// s = +1, so it settles where eqs. (15)-(16) have i' = w' = 0:
//   w = (Ki e / Ra - lambda^2 TL) / (Ki Kb / Ra + Bm)  (the defaults, lambda = 1, TL = 0.3).
// Every solver stage must see s = +1: when the first stage of each step read 0 (the gear had
// not moved yet within the step), rk4 felt 5/6 of TL and settled at 3.2432 rad/s instead of
// 3.1959, and dopri45 at yet another speed, whatever the step.
TEST(Backlash, CoupledMotorFeelsItsLoadThroughEveryStage) {
  const double Ra = 7.56, Kb = 3.475, Ki = 3.475, Bm = 0.03475, TL = 0.3, e = 12.0;
  const double w_steady = (Ki * e / Ra - TL) / (Ki * Kb / Ra + Bm);
  for (const char* sim : {R"({"t_end": 3, "solver": "rk4", "max_step": 0.001})",
                          R"({"t_end": 3, "solver": "dopri45", "rtol": 1e-9, "atol": 1e-12})"}) {
    auto r = run_json(diagram(R"([
        {"id": "v", "type": "constant", "params": {"value": 12}},
        {"id": "motor", "type": "dc_motor", "params": {"JL": 0.05, "TL": 0.3}},
        {"id": "gear", "type": "backlash", "params": {"m": 1, "CR": 0.2, "CL": -0.2, "initial": 0}},
        {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                              R"([{"from": "v.y", "to": "motor.voltage"}, {"from": "motor.theta", "to": "gear.u"},
                                  {"from": "gear.mode", "to": "motor.engagement"}, {"from": "motor.omega", "to": "log.u1"},
                                  {"from": "gear.mode", "to": "log.u2"}])",
                              sim));
    const auto& tr = r.recorder.trace("log");
    const auto w = tr.column("motor.omega"), mode = tr.column("gear.mode");
    ASSERT_EQ(tr.t.size(), 6u) << sim;  // t = 0, 0.5, ..., 2.5 (a hit at t_end is not taken)
    for (std::size_t k = 1; k < mode.size(); ++k) EXPECT_EQ(mode[k], 1.0) << sim << " t = " << tr.t[k];
    // Settled: the slowest time constant is about (Jm + JL) / (Ki Kb / Ra + Bm) = 0.07 s.
    EXPECT_NEAR(w.back(), w_steady, 1e-9) << sim;
  }
}

// CL must lie below CR: equal or above is refused on CL.
TEST(Backlash, RejectsCLNotBelowCR) {
  auto with = [](const char* params) {
    return diagram(R"([
        {"id": "src", "type": "sine"},
        {"id": "b", "type": "backlash", "params": )" +
                       std::string(params) + R"(},
        {"id": "log", "type": "scope"}])",
                   R"([{"from": "src.y", "to": "b.u"}, {"from": "b.y", "to": "log.u1"}])");
  };
  expect_rejected(with(R"({"CR": 0.2, "CL": 0.2})"), "param.value", "/blocks/1/params/CL");
  expect_rejected(with(R"({"CR": 0.2, "CL": 0.3})"), "param.value", "/blocks/1/params/CL");
  expect_rejected(with(R"({"CL": 0.5})"), "param.value", "/blocks/1/params/CL");  // default CR 0.5
  expect_rejected(with(R"({"m": 0})"), "param.type", "/blocks/1/params/m");
}

}  // namespace
