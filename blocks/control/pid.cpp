#include "control/pid.h"

#include <algorithm>
#include <utility>

#include "block_util.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

Pid::Pid(const Params& p)
    : Kp_(p.number("Kp")),
      Ki_(p.number("Ki")),
      Kd_(p.number("Kd")),
      Tm_(p.number("period")),
      a_(p.number("Nf") / (p.number("Nf") + p.number("period"))),
      error_input_(p.boolean("error_input")) {
  if (p.has("lower")) lower_ = p.number("lower");
  if (p.has("upper")) upper_ = p.number("upper");
  if (lower_ && upper_ && *lower_ > *upper_)
    throw ParamError("upper", "expected upper >= lower (" + num(*lower_) + "), got " + num(*upper_));
  if (error_input_) {
    add_input("error", 1);
  } else {
    add_input("reference", 1);
    add_input("measurement", 1);
  }
  add_output("u", 1);
  set_discrete_state_size(3);
  set_sample_time(discrete_sample_time(p));
}

Pid::Step Pid::step(const BlockContext& ctx) const {
  const double e = error_input_ ? ctx.in_scalar(0) : ctx.in_scalar(0) - ctx.in_scalar(1);
  const ConstVector s = ctx.xd();  // [I, D, e_prev]
  double I = s[0] + Tm_ * e;
  const double D = a_ * s[1] + (1.0 - a_) * (e - s[2]) / Tm_;
  double u = Kp_ * e + Ki_ * I + Kd_ * D;
  const bool high = upper_ && u > *upper_;
  const bool low = lower_ && u < *lower_;
  // Clamping: the output is clipped, and the integral does not grow further into the limit.
  // (The output is not recomputed from the held integral: that would settle below the limit.)
  if ((high && Ki_ * e > 0.0) || (low && Ki_ * e < 0.0)) I = s[0];
  if (upper_) u = std::min(u, *upper_);
  if (lower_) u = std::max(u, *lower_);
  return {u, I, D};
}

void Pid::output(const BlockContext& ctx) const { ctx.out_scalar(0) = step(ctx).u; }

void Pid::update(const BlockContext& ctx, Vector xd) const {
  const Step s = step(ctx);
  xd[0] = s.I;
  xd[1] = s.D;
  xd[2] = error_input_ ? ctx.in_scalar(0) : ctx.in_scalar(0) - ctx.in_scalar(1);
}

void register_pid(Registry& registry) {
  BlockTypeInfo info;
  info.type = "pid";
  info.category = "control";
  info.doc =
      "Discrete parallel PID: e = reference - measurement (or the error input), I(k) = I(k-1) + Tm e(k), "
      "D(k) = a D(k-1) + (1 - a)(e(k) - e(k-1))/Tm with a = Nf/(Nf + Tm), u = Kp e + Ki I + Kd D, clipped to "
      "[lower, upper] when given, with clamping anti-windup: at a hit where u (computed with the new I(k)) is "
      "beyond a limit and Ki e pushes it further, the stored integral keeps I(k-1), and the output is u clipped "
      "(not recomputed from the kept integral). States start at 0, so the first hit's D sees e(0) - 0 (a "
      "derivative kick when e(0) != 0). Against Simulink's Discrete PID Controller: its default integrator is "
      "forward Euler, I(k) = I(k-1) + Tm e(k-1), one sample behind this backward-Euler sum; its filter "
      "coefficient N (1/s) is 1/Nf here.";
  info.inputs = {{"reference", "1", "set point r (unless error_input)"},
                 {"measurement", "1", "measured output y (unless error_input)"},
                 {"error", "1", "e = r - y (only with error_input)"}};
  info.outputs = {{"u", "1", "control"}};
  info.params = {
      param("Kp", ParamType::Number).def(1).doc("proportional gain"),
      param("Ki", ParamType::Number).def(0).unit("1/s").doc("integral gain (per second, times Kp's unit)"),
      param("Kd", ParamType::Number).def(0).unit("s").doc("derivative gain (seconds, times Kp's unit)"),
      param("Nf", ParamType::Number).def(0).unit("s").nonnegative().doc("derivative filter time constant; 0: none"),
      param("period", ParamType::Number).unit("s").positive().doc("sample period Tm"),
      offset_param(),
      param("lower", ParamType::Number).optional().doc("lower output limit; absent: none"),
      param("upper", ParamType::Number).optional().doc("upper output limit; absent: none"),
      param("error_input", ParamType::Boolean).def(false).doc("read one input `error` instead of reference and measurement"),
  };
  info.factory = make_factory<Pid>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
