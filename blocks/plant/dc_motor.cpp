#include "plant/dc_motor.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "blockflow/codegen.h"
#include "builtin_blocks.h"
#include "kernel_texts.h"

namespace blockflow::blocks {

DcMotor::DcMotor(const Params& p)
    : p_{p.number("La"), p.number("Ra"), p.number("Kb"), p.has("Ki") ? p.number("Ki") : p.number("Kb"), p.number("Jm"),
         p.number("Bm"), p.number("gear_ratio"), p.number("JL"), p.number("TL"), false} {
  p_.coupled = p_.JL != 0.0 || p_.TL != 0.0;
  const Eigen::VectorXd x0 = p.vector("initial");
  if (x0.size() != 1 && x0.size() != 3)
    throw ParamError("initial", "expected [current, omega, theta] (3 numbers) or one number for all three, got " +
                                    std::to_string(x0.size()) + " numbers");
  initial_ = x0.size() == 1 ? Eigen::Vector3d::Constant(x0[0]) : Eigen::Vector3d(x0);
  add_input("voltage", 1);
  if (p_.coupled) add_input("engagement", 1);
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
  const double s = p_.coupled ? ctx.in_scalar(1) : 0.0;
  if (!kernels::dc_motor_derivatives(p_, x[0], x[1], ctx.in_scalar(0), s, xdot.data())) {
    // a miswired signal, which would scale J_eq and the load
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", s);
    throw std::runtime_error(std::string("its engagement input is ") + text +
                             "; expected -1, 0 or +1 (a backlash block's mode output)");
  }
}

// Compiled mode: the same kernel, with the constants written in.
bool DcMotor::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase == CodePhase::Output) {
    w.line(w.out(0) + " = " + w.x(2) + "; " + w.out(1) + " = " + w.x(1) + "; " + w.out(2) + " = " + w.x(0) + ";");
    return true;
  }
  if (phase != CodePhase::Derivatives) return false;
  w.prelude("kernels/dc_motor_kernel.h", kernel_text::dc_motor_kernel);
  const auto n = [](double v) { return CodeWriter::number(v); };
  w.line("{");
  w.line("  static constexpr blockflow::kernels::DcMotorParams p{" + n(p_.La) + ", " + n(p_.Ra) + ", " + n(p_.Kb) + ", " +
         n(p_.Ki) + ", " + n(p_.Jm) + ", " + n(p_.Bm) + ", " + n(p_.lambda) + ", " + n(p_.JL) + ", " + n(p_.TL) + ", " +
         (p_.coupled ? "true" : "false") + "};");
  w.line("  if (!blockflow::kernels::dc_motor_derivatives(p, " + w.x(0) + ", " + w.x(1) + ", " + w.in(0) + ", " +
         (p_.coupled ? w.in(1) : std::string("0.0")) + ", &" + w.xdot(0) + ")) " + w.fallback());
  w.line("}");
  return true;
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
