#include "plant/dc_motor.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "builtin_blocks.h"

namespace blockflow::blocks {

DcMotor::DcMotor(const Params& p)
    : La_(p.number("La")),
      Ra_(p.number("Ra")),
      Kb_(p.number("Kb")),
      Ki_(p.has("Ki") ? p.number("Ki") : p.number("Kb")),
      Jm_(p.number("Jm")),
      Bm_(p.number("Bm")),
      lambda_(p.number("gear_ratio")),
      JL_(p.number("JL")),
      TL_(p.number("TL")),
      coupled_(JL_ != 0.0 || TL_ != 0.0) {
  const Eigen::VectorXd x0 = p.vector("initial");
  if (x0.size() != 1 && x0.size() != 3)
    throw ParamError("initial", "expected [current, omega, theta] (3 numbers) or one number for all three, got " +
                                    std::to_string(x0.size()) + " numbers");
  initial_ = x0.size() == 1 ? Eigen::Vector3d::Constant(x0[0]) : Eigen::Vector3d(x0);
  add_input("voltage", 1);
  if (coupled_) add_input("engagement", 1);
  add_output("theta", 1);
  add_output("omega", 1);
  add_output("current", 1);
  set_no_direct_feedthrough();  // every output is a state
  set_continuous_state_size(3);
  set_sample_time(SampleTime::continuous());
}

void DcMotor::initialize(Vector x0, Vector) const { x0 = initial_; }

void DcMotor::output(const BlockContext& ctx) const {
  const ConstVector x = ctx.x();
  ctx.out_scalar(0) = x[2];
  ctx.out_scalar(1) = x[1];
  ctx.out_scalar(2) = x[0];
}

void DcMotor::derivatives(const BlockContext& ctx, Vector xdot) const {
  const ConstVector x = ctx.x();
  const double ia = x[0], omega = x[1];
  const double ea = ctx.in_scalar(0);
  double J = Jm_, load = 0.0;
  if (coupled_) {
    const double s = ctx.in_scalar(1);
    if (s != 0.0 && s != 1.0 && s != -1.0) {  // a miswired signal, which would scale J_eq and the load
      char text[32];
      std::snprintf(text, sizeof text, "%.17g", s);
      throw std::runtime_error(std::string("its engagement input is ") + text +
                               "; expected -1, 0 or +1 (a backlash block's mode output)");
    }
    J += lambda_ * lambda_ * JL_ * std::fabs(s);
    load = lambda_ * lambda_ * TL_ * s;
  }
  xdot[0] = (ea - Ra_ * ia - Kb_ * omega) / La_;      // eq. (15)
  xdot[1] = (Ki_ * ia - Bm_ * omega - load) / J;      // eq. (16)
  xdot[2] = omega;
}

void register_dc_motor(Registry& registry) {
  BlockTypeInfo info;
  info.type = "dc_motor";
  info.category = "plant";
  info.doc =
      "Armature-controlled DC motor: La di/dt = e - Ra i - Kb w, "
      "J_eq dw/dt = Ki i - Bm w - lambda^2 TL s, dtheta/dt = w, with J_eq = Jm + lambda^2 JL |s|. States "
      "[current, omega, theta] start at `initial` (default 0); the outputs are states, so the motor breaks algebraic loops. With the "
      "defaults (JL = TL = 0) it is linear and has only the voltage input; with JL or TL set it also reads the "
      "gear's engagement s (+1 engaged moving up, -1 down, 0 in the dead band: a backlash block's mode output; any other value stops the run, run.block). "
      "s is read at every solver stage; when the teeth engage J_eq steps up with omega continuous (no impact is "
      "modelled). The engine does not locate the instants at which s switches (no "
      "zero-crossing detection), so with JL or TL set a step across a switch is only first-order accurate: the results "
      "converge to first order in max_step, and a motor stalled against a load torque may chatter between modes (dopri45 then shrinks its "
      "step to follow every switch and can take millions of steps: use rk4 with a max_step for such a run). Baruch et al. (2005), eqs. 15-16, as corrected in SPEC S1.";
  info.inputs = {{"voltage", "1", "armature voltage e_a (V)"},
                 {"engagement", "1", "only when JL or TL is set: s in {-1, 0, +1}"}};
  info.outputs = {{"theta", "1", "rotor angle (rad)"}, {"omega", "1", "rotor speed (rad/s)"}, {"current", "1", "armature current (A)"}};
  info.params = {
      param("La", ParamType::Number).def(0.055).unit("H").positive().doc("armature inductance"),
      param("Ra", ParamType::Number).def(7.56).unit("Ohm").positive().doc("armature resistance"),
      param("Kb", ParamType::Number).def(3.475).unit("V s/rad").nonnegative().doc("back-EMF constant"),
      param("Ki", ParamType::Number).optional().unit("N m/A").nonnegative().doc("torque constant; absent: equal to Kb (SI units)"),
      param("Jm", ParamType::Number).def(0.068).unit("kg m^2").positive().doc("rotor inertia"),
      param("Bm", ParamType::Number).def(0.03475).unit("N m s/rad").nonnegative().doc("viscous friction"),
      param("gear_ratio", ParamType::Number).def(1).positive().doc("lambda = N1/N2"),
      param("JL", ParamType::Number).def(0).unit("kg m^2").nonnegative().doc("load-side inertia; the motor feels lambda^2 JL while engaged (s != 0)"),
      param("TL", ParamType::Number).def(0).unit("N m").doc("load-side torque; enters as lambda^2 TL s, so only while engaged and with its sign (eq. 16 scales it by lambda^2, as printed)"),
      param("initial", ParamType::Vector).def(nlohmann::json::array({0, 0, 0})).max_elements(3)
          .doc("state at t = 0: [current (A), omega (rad/s), theta (rad)], or one number for all three"),
  };
  info.factory = make_factory<DcMotor>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
