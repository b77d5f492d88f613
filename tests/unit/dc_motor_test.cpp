#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <unsupported/Eigen/MatrixFunctions>

#include "unit/block_test_util.h"

// The DC motor of SPEC §S1 (Baruch et al. 2005, eqs. 15-16 corrected):
//   La di/dt = e - Ra i - Kb w,   J dw/dt = Ki i - Bm w - lambda^2 TL s,   dtheta/dt = w.
// The truths below come from the linear model itself: the exact zero-order-hold discretisation
// (matrix exponential) and the algebraic steady state, never from a previous run.

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

// SPEC §S1, Table 1 defaults (Ki = Kb by the SPEC's [D] decision).
constexpr double kLa = 0.055, kRa = 7.56, kKb = 3.475, kJm = 0.068, kBm = 0.03475;

struct Motor {
  double La = kLa, Ra = kRa, Kb = kKb, Ki = kKb, J = kJm, Bm = kBm;
};

// x' = A x + B e + c over x = [i_a, omega, theta]; c is a constant drive (the load torque term).
Eigen::Matrix3d a_matrix(const Motor& m) {
  Eigen::Matrix3d A;
  A << -m.Ra / m.La, -m.Kb / m.La, 0.0,  //
      m.Ki / m.J, -m.Bm / m.J, 0.0,      //
      0.0, 1.0, 0.0;
  return A;
}

// Exact discretisation over one period Tm with the drive held: exp([[A, b], [0, 0]] Tm) =
// [[Ad, Bd], [0, 1]], so x(t + Tm) = Ad x(t) + Bd for the held forcing b.
struct Zoh {
  Eigen::Matrix3d Ad;
  Eigen::Vector3d Bd;  // response to a unit held forcing b
};
Zoh exact_zoh(const Eigen::Matrix3d& A, const Eigen::Vector3d& b, double Tm) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M.topLeftCorner<3, 3>() = A;
  M.topRightCorner<3, 1>() = b;
  const Eigen::Matrix4d E = (M * Tm).exp();
  return {E.topLeftCorner<3, 3>(), E.topRightCorner<3, 1>()};
}

// Steady speed with voltage V and load torque term lambda^2 TL s: from i = (V - Kb w)/Ra and
// Ki i = Bm w + lambda^2 TL s, w = (Ki V / Ra - lambda^2 TL s) / (Bm + Ki Kb / Ra).
double steady_speed(const Motor& m, double V, double load = 0.0) {
  return (m.Ki * V / m.Ra - load) / (m.Bm + m.Ki * m.Kb / m.Ra);
}

std::string motor_block(const std::string& params) {
  return R"({"id": "motor", "type": "dc_motor", "params": )" + params + "}";
}

// sine (35.5 sin(t + pi/2) = 35.5 cos t) -> zero_order_hold 0.01 -> motor -> scope every 0.01.
std::string zoh_cosine_drive(const std::string& simulation) {
  return diagram(R"([
      {"id": "src", "type": "sine", "params": {"amplitude": 35.5, "frequency": 1, "phase": 1.5707963267948966}},
      {"id": "hold", "type": "zero_order_hold", "params": {"period": 0.01}},
      )" + motor_block("{}") + R"(,
      {"id": "log", "type": "scope", "params": {"period": 0.01}}])",
                 R"([{"from": "src.y", "to": "hold.u"}, {"from": "hold.y", "to": "motor.voltage"},
                     {"from": "motor.theta", "to": "log.u1"}, {"from": "motor.omega", "to": "log.u2"},
                     {"from": "motor.current", "to": "log.u3"}])",
                 simulation);
}

struct MaxErrors {
  double theta = 0, omega = 0, current = 0;
};

// Largest |recorded - reference| of each state over the trace, rows at t_k = k 0.01.
MaxErrors max_errors(const blockflow::MemoryRecorder::Trace& tr, const std::vector<Eigen::Vector3d>& ref) {
  const auto theta = tr.column("motor.theta"), omega = tr.column("motor.omega"), current = tr.column("motor.current");
  EXPECT_EQ(theta.size(), ref.size());
  MaxErrors e;
  for (std::size_t k = 0; k < std::min(theta.size(), ref.size()); ++k) {
    EXPECT_NEAR(tr.t[k], static_cast<double>(k) * 0.01, 1e-12);
    e.current = std::max(e.current, std::fabs(current[k] - ref[k][0]));
    e.omega = std::max(e.omega, std::fabs(omega[k] - ref[k][1]));
    e.theta = std::max(e.theta, std::fabs(theta[k] - ref[k][2]));
  }
  return e;
}

// The input the hold applies over [t_k, t_k+1): 35.5 sin(t_k + pi/2) = 35.5 cos(t_k).
double held_cosine(std::size_t k) { return 35.5 * std::cos(static_cast<double>(k) * 0.01); }

// The exact solution at the 2000 hits t_k = k 0.01 of [0, 20): x_{k+1} = Ad x_k + Bd u_k,
// u_k = 35.5 cos(t_k), x_0 = 0.
std::vector<Eigen::Vector3d> exact_zoh_cosine() {
  const Zoh z = exact_zoh(a_matrix(Motor{}), Eigen::Vector3d(1.0 / kLa, 0.0, 0.0), 0.01);
  std::vector<Eigen::Vector3d> xs;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < 2000; ++k) {
    xs.push_back(x);
    x = z.Ad * x + z.Bd * held_cosine(k);
  }
  return xs;
}

// Classical rk4 written out for the linear model, 10 steps of 1 ms per hit with u_k held: what
// the engine's rk4 must compute, up to the rounding of the step size.
std::vector<Eigen::Vector3d> rk4_zoh_cosine() {
  const Eigen::Matrix3d A = a_matrix(Motor{});
  const Eigen::Vector3d B(1.0 / kLa, 0.0, 0.0);
  const double h = 0.001;
  std::vector<Eigen::Vector3d> xs;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < 2000; ++k) {
    xs.push_back(x);
    const Eigen::Vector3d b = B * held_cosine(k);
    for (int j = 0; j < 10; ++j) {
      const Eigen::Vector3d k1 = A * x + b;
      const Eigen::Vector3d k2 = A * (x + 0.5 * h * k1) + b;
      const Eigen::Vector3d k3 = A * (x + 0.5 * h * k2) + b;
      const Eigen::Vector3d k4 = A * (x + h * k3) + b;
      x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
  }
  return xs;
}

// SPEC §S1: rk4 with 10 sub-steps of 1 ms per Tm against the exact ZOH solution (20 s of
// 35.5 cos t): the angle error is < 2e-8 rad; the bound here is 1e-7 (the angle swings by
// ~10 rad). The speed and current errors are largest at the first hit after t = 0, where the input steps
// from 0 to 35.5 V: the fast mode (-107 rad/s) then carries ~35.5 / (La 107) = 6 A, and rk4's
// relative error on it is (h 107)^5 / 120 = 1.2e-7 per step, ~1e-6 A per step for a few steps;
// hence 1e-5 on speed and current. Besides, the trace must equal classical rk4 written out
// in the test for the same linear model (to rounding: 1e-10).
TEST(DcMotor, MatchesExactZohDiscretisationWithRk4) {
  auto r = run_json(zoh_cosine_drive(R"({"t_end": 20, "solver": "rk4", "max_step": 0.001})"));
  const auto& tr = r.recorder.trace("log");
  const MaxErrors e = max_errors(tr, exact_zoh_cosine());
  EXPECT_LT(e.theta, 1e-7);
  EXPECT_LT(e.omega, 1e-5);
  EXPECT_LT(e.current, 1e-5);
  const MaxErrors m = max_errors(tr, rk4_zoh_cosine());
  EXPECT_LT(m.theta, 1e-10);
  EXPECT_LT(m.omega, 1e-10);
  EXPECT_LT(m.current, 1e-10);
}

// The same with the variable-step solver at rtol 1e-10, atol 1e-12 (SPEC §S1: any variable-step
// solver at 1e-8 or better is acceptable). Steps land on every hit, so the held input is exact
// and the error is set by the tolerance, not by a fixed sub-step.
TEST(DcMotor, MatchesExactZohDiscretisationWithDopri45) {
  auto r = run_json(zoh_cosine_drive(
      R"({"t_end": 20, "solver": "dopri45", "rtol": 1e-10, "atol": 1e-12, "max_step": 0.01})"));
  const MaxErrors e = max_errors(r.recorder.trace("log"), exact_zoh_cosine());
  EXPECT_LT(e.theta, 1e-7);
  EXPECT_LT(e.omega, 1e-6);
  EXPECT_LT(e.current, 1e-6);
}

// constant V -> motor `params`, [engagement from a constant s] -> scope at every major step.
std::string constant_drive(double V, const std::string& params, const char* engagement = nullptr,
                           double t_end = 2.0) {
  std::string blocks = R"([{"id": "v", "type": "constant", "params": {"value": )" + std::to_string(V) + "}},\n" +
                       motor_block(params) + ",\n";
  std::string connections = R"([{"from": "v.y", "to": "motor.voltage"},)";
  if (engagement) {
    blocks += R"({"id": "s", "type": "constant", "params": {"value": )" + std::string(engagement) + "}},\n";
    connections += R"({"from": "s.y", "to": "motor.engagement"},)";
  }
  blocks += R"({"id": "log", "type": "scope", "params": {"period": 0.01}}])";
  connections += R"({"from": "motor.theta", "to": "log.u1"}, {"from": "motor.omega", "to": "log.u2"},
                    {"from": "motor.current", "to": "log.u3"}])";
  return diagram(blocks, connections,
                 R"({"t_end": )" + std::to_string(t_end) + R"(, "solver": "rk4", "max_step": 0.001})");
}

// 10 V: w -> Ki 10 / (Ra Bm + Ki Kb) = 2.81643 rad/s (SPEC §S1: 0.2816 (rad/s)/V), and
// i -> Bm w / Ki. The slowest nonzero pole is -30.78 rad/s: after 1.99 s the transient is
// e^(-61) of the start, and rk4's fixed point of x' = A x + b is the exact equilibrium, so the
// last sample is the steady state to rounding.
TEST(DcMotor, SteadySpeedAtTenVolts) {
  auto r = run_json(constant_drive(10.0, "{}"));
  const auto& tr = r.recorder.trace("log");
  const double w = tr.column("motor.omega").back();
  const double i = tr.column("motor.current").back();
  const double expected = kKb * 10.0 / (kRa * kBm + kKb * kKb);
  EXPECT_NEAR(expected / 10.0, 0.2816, 5e-5);  // the SPEC's rounded gain, as a cross-check
  EXPECT_NEAR(w, expected, 1e-9 * expected);
  EXPECT_NEAR(i, kBm * expected / kKb, 1e-9 * kBm * expected / kKb);
}

// Without Ki the torque constant is Kb: with Kb = 2 the steady speed is 2 V / (Ra Bm + 2 * 2)
// (if Ki stayed 3.475 it would be 3.475 V / (Ra Bm + 3.475 * 2), 11 % higher). With Ki given
// explicitly (Kb = 2, Ki = 3) it is 3 V / (Ra Bm + 3 * 2). A smaller Kb slows the mechanical
// pole (to -8.83 rad/s for Kb = Ki = 2, -13.4 for Ki = 3): after 3.99 s the transient is e^(-35).
TEST(DcMotor, KiDefaultsToKb) {
  const double V = 10.0;
  {
    auto r = run_json(constant_drive(V, R"({"Kb": 2})", nullptr, 4.0));
    const double w = r.recorder.trace("log").column("motor.omega").back();
    const double expected = 2.0 * V / (kRa * kBm + 2.0 * 2.0);
    EXPECT_NEAR(w, expected, 1e-9 * expected);
    const double if_ki_stayed = kKb * V / (kRa * kBm + kKb * 2.0);
    EXPECT_GT(std::fabs(if_ki_stayed - expected), 0.1);  // the check can tell the two apart
  }
  {
    auto r = run_json(constant_drive(V, R"({"Kb": 2, "Ki": 3})", nullptr, 4.0));
    const double w = r.recorder.trace("log").column("motor.omega").back();
    const double expected = 3.0 * V / (kRa * kBm + 3.0 * 2.0);
    EXPECT_NEAR(w, expected, 1e-9 * expected);
  }
}

// From a state given by `initial` = [i0, w0, theta0] with 0 V, the motor follows the free
// response x(t) = exp(A t) x0 of the linear model, at every 0.01 s row. rk4 of 1 ms errs on
// the fast mode (-107 rad/s, excited by i0 = 2 A) by (h 107)^5 / 120 = 1.2e-7 of it per step,
// which decays as fast: 1e-6 on current and speed, 1e-8 on the angle.
TEST(DcMotor, StartsFromItsInitialState) {
  auto r = run_json(constant_drive(0.0, R"({"initial": [2, -3, 0.5]})"));
  const auto& tr = r.recorder.trace("log");
  const Eigen::Vector3d x0(2.0, -3.0, 0.5);
  const Eigen::Matrix3d A = a_matrix(Motor{});
  const auto theta = tr.column("motor.theta"), omega = tr.column("motor.omega"), current = tr.column("motor.current");
  ASSERT_EQ(theta.size(), 200u);
  EXPECT_EQ(theta[0], 0.5);
  EXPECT_EQ(omega[0], -3.0);
  EXPECT_EQ(current[0], 2.0);
  for (std::size_t k = 0; k < theta.size(); ++k) {
    const Eigen::Vector3d x = (A * tr.t[k]).exp() * x0;
    EXPECT_NEAR(current[k], x[0], 1e-6) << "t = " << tr.t[k];
    EXPECT_NEAR(omega[k], x[1], 1e-6) << "t = " << tr.t[k];
    EXPECT_NEAR(theta[k], x[2], 1e-8) << "t = " << tr.t[k];
  }
  // One number is every state's; a state of another size is refused at the parameter.
  const auto same = run_json(constant_drive(0.0, R"({"initial": 0.25})")).recorder.trace("log");
  EXPECT_EQ(same.rows[0], (std::vector<double>{0.25, 0.25, 0.25}));
  expect_rejected(constant_drive(0.0, R"({"initial": [1, 2]})"), "param.value", "/blocks/1/params/initial");
  expect_rejected(constant_drive(0.0, R"({"initial": [1, 2, 3, 4]})"), "param.type", "/blocks/1/params/initial");
}

TEST(DcMotor, RejectsBadParameters) {
  // blocks: 0 = v, 1 = motor
  expect_rejected(constant_drive(10.0, R"({"La": 0})"), "param.type", "/blocks/1/params/La");
  expect_rejected(constant_drive(10.0, R"({"Ra": -1})"), "param.type", "/blocks/1/params/Ra");
  expect_rejected(constant_drive(10.0, R"({"Jm": 0})"), "param.type", "/blocks/1/params/Jm");
  expect_rejected(constant_drive(10.0, R"({"Kb": -0.5})"), "param.type", "/blocks/1/params/Kb");
  expect_rejected(constant_drive(10.0, R"({"gear_ratio": 0})"), "param.type", "/blocks/1/params/gear_ratio");
  expect_rejected(constant_drive(10.0, R"({"JL": -0.1})"), "param.type", "/blocks/1/params/JL");
  expect_rejected(constant_drive(10.0, R"({"La": "big"})"), "param.type", "/blocks/1/params/La");
}

// The engagement input exists only when JL or TL is set: unconnected it is refused; with the
// defaults there is no such port to connect.
TEST(DcMotor, EngagementInputExistsOnlyWithALoad) {
  expect_rejected(constant_drive(10.0, R"({"JL": 0.01})"), "connect.unconnected", "/blocks/1");
  expect_rejected(constant_drive(10.0, R"({"TL": 0.5})"), "connect.unconnected", "/blocks/1");
  expect_rejected(constant_drive(10.0, "{}", "1"), "connect.unknown_port", "/connections/1/to");
}

// Engaged (s = 1), JL = 0.01 through gear_ratio 2: the motor is the linear model with
// J = Jm + lambda^2 JL = 0.068 + 4 * 0.01 = 0.108. Its 10 V step response against the exact
// discretisation x_{k+1} = Ad x_k + Bd 10 at every 0.01 s for 2 s. The steady speed does not
// depend on J, so the trajectory is what tells J: with J = Jm it differs by far more than
// the tolerance (checked, so the test can see a wrong J).
TEST(DcMotor, EngagedLoadAddsReflectedInertia) {
  auto r = run_json(constant_drive(10.0, R"({"JL": 0.01, "gear_ratio": 2})", "1"));
  const auto& tr = r.recorder.trace("log");
  const auto theta = tr.column("motor.theta"), omega = tr.column("motor.omega");
  ASSERT_EQ(theta.size(), 200u);
  Motor coupled;
  coupled.J = kJm + 4.0 * 0.01;
  const Eigen::Vector3d B(1.0 / kLa, 0.0, 0.0);
  const Zoh z = exact_zoh(a_matrix(coupled), B, 0.01);
  const Zoh z_bare = exact_zoh(a_matrix(Motor{}), B, 0.01);
  Eigen::Vector3d x = Eigen::Vector3d::Zero(), x_bare = x;
  double err = 0, err_omega = 0, bare_gap = 0;
  for (std::size_t k = 0; k < theta.size(); ++k) {
    err = std::max(err, std::fabs(theta[k] - x[2]));
    err_omega = std::max(err_omega, std::fabs(omega[k] - x[1]));
    bare_gap = std::max(bare_gap, std::fabs(theta[k] - x_bare[2]));
    x = z.Ad * x + z.Bd * 10.0;
    x_bare = z_bare.Ad * x_bare + z_bare.Bd * 10.0;
  }
  EXPECT_LT(err, 1e-7);
  EXPECT_LT(err_omega, 1e-6);
  EXPECT_GT(bare_gap, 1e-2);
}

// Load torque TL = 0.5 through gear_ratio 2 (lambda^2 TL = 2 N m), JL = 0.01, 10 V. Steady speed
// (Ki V / Ra - lambda^2 TL s) / (Bm + Ki Kb / Ra):
//   s = +1: (4.59656 - 2) / 1.63205 = 1.59098 rad/s      (the torque opposes upward motion)
//   s = -1: (4.59656 + 2) / 1.63205 = 4.04187 rad/s
//   s =  0: no torque, J = Jm: the nominal 2.81643 rad/s
// Poles with J = 0.108 are about -17.2 and -120.5 rad/s: after 3 s the transient is e^(-51).
TEST(DcMotor, LoadTorqueActsWithTheEngagementSign) {
  const double V = 10.0, load = 4.0 * 0.5;
  const Motor m;
  struct Case {
    const char* s;
    double expected;
  } cases[] = {{"1", steady_speed(m, V, load)}, {"-1", steady_speed(m, V, -load)}, {"0", steady_speed(m, V)}};
  EXPECT_NEAR(cases[0].expected, 1.59098, 1e-5);
  EXPECT_NEAR(cases[1].expected, 4.04187, 1e-5);
  EXPECT_NEAR(cases[2].expected, 2.81643, 1e-5);
  for (const Case& c : cases) {
    auto r = run_json(constant_drive(V, R"({"JL": 0.01, "TL": 0.5, "gear_ratio": 2})", c.s, 3.0));
    const double w = r.recorder.trace("log").column("motor.omega").back();
    EXPECT_NEAR(w, c.expected, 1e-9 * c.expected) << "s = " << c.s;
  }
}

// s is a mode, -1, 0 or +1: anything else (a miswired signal, 0.5) stops the run naming the
// motor, instead of scaling J_eq and the load torque unnoticed.
TEST(DcMotor, AnEngagementOtherThanAModeStopsTheRun) {
  for (const char* s : {"0.5", "2", "-0.25"}) {
    try {
      run_json(constant_drive(10.0, R"({"JL": 0.01, "TL": 0.5})", s));
      ADD_FAILURE() << "s = " << s << " was accepted";
    } catch (const blockflow::RunError& e) {
      EXPECT_EQ(e.id(), "run.block") << s;
      EXPECT_NE(std::string(e.what()).find("block 'motor' (dc_motor) failed in derivatives()"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(std::string("its engagement input is ") + s + "; expected -1, 0 or +1"),
                std::string::npos)
          << e.what();
    }
  }
}

// Disengaged (s = 0) the load is absent entirely: the trajectory is the bare motor's, J = Jm,
// against the exact discretisation of the nominal model.
TEST(DcMotor, DisengagedMotorIsTheBareMotor) {
  auto r = run_json(constant_drive(10.0, R"({"JL": 0.05, "TL": 0.5, "gear_ratio": 2})", "0"));
  const auto theta = r.recorder.trace("log").column("motor.theta");
  const Zoh z = exact_zoh(a_matrix(Motor{}), Eigen::Vector3d(1.0 / kLa, 0.0, 0.0), 0.01);
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  double err = 0;
  for (double th : theta) {
    err = std::max(err, std::fabs(th - x[2]));
    x = z.Ad * x + z.Bd * 10.0;
  }
  EXPECT_LT(err, 1e-7);
}

// Engaged with a load torque, the trajectory too: x' = A(J) x + [e/La, -lambda^2 TL s / J, 0],
// a constant forcing, discretised exactly with the augmented exponential.
TEST(DcMotor, EngagedLoadTorqueTrajectoryMatchesExactSolution) {
  auto r = run_json(constant_drive(10.0, R"({"JL": 0.01, "TL": 0.5, "gear_ratio": 2})", "1"));
  const auto theta = r.recorder.trace("log").column("motor.theta");
  Motor coupled;
  coupled.J = kJm + 4.0 * 0.01;
  const Eigen::Vector3d forcing(10.0 / kLa, -4.0 * 0.5 / coupled.J, 0.0);
  const Zoh z = exact_zoh(a_matrix(coupled), forcing, 0.01);
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  double err = 0;
  for (double th : theta) {
    err = std::max(err, std::fabs(th - x[2]));
    x = z.Ad * x + z.Bd;  // unit multiple of the held forcing
  }
  EXPECT_LT(err, 1e-7);
}

}  // namespace
