#include "nonlinear/backlash.h"

#include <utility>

#include "block_util.h"
#include "blockflow/codegen.h"
#include "builtin_blocks.h"
#include "kernel_texts.h"
#include "kernels/backlash_kernel.h"

namespace blockflow::blocks {

Backlash::Backlash(const Params& p)
    : m_(p.number("m")), CR_(p.number("CR")), CL_(p.number("CL")), initial_(p.number("initial")) {
  if (!(CL_ < CR_)) throw ParamError("CL", "expected CL < CR (" + num(CR_) + "), got " + num(CL_));
  add_input("u", 1);
  add_output("y", 1);
  add_output("mode", 1);
  set_discrete_state_size(2);
  set_sample_time(SampleTime::continuous());
}

void Backlash::initialize(Vector, Vector xd0) const {
  xd0[0] = initial_;
  xd0[1] = 0.0;
}

void Backlash::output(const BlockContext& ctx) const {
  const ConstVector memory = ctx.xd();
  const kernels::BacklashPlay p = kernels::backlash_play(m_, CR_, CL_, ctx.in_scalar(0), memory[0], memory[1]);
  ctx.out_scalar(0) = p.y;
  ctx.out_scalar(1) = p.mode;
}

void Backlash::update(const BlockContext& ctx, Vector xd) const {
  xd[0] = ctx.out_scalar(0);
  xd[1] = ctx.out_scalar(1);
}

// Compiled mode: the same kernel, with the constants written in.
bool Backlash::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase == CodePhase::Output) {
    w.prelude("kernels/backlash_kernel.h", kernel_text::backlash_kernel);
    w.line("{");
    w.line("  const blockflow::kernels::BacklashPlay p = blockflow::kernels::backlash_play(" + CodeWriter::number(m_) + ", " +
           CodeWriter::number(CR_) + ", " + CodeWriter::number(CL_) + ", " + w.in(0) + ", " + w.xd(0) + ", " + w.xd(1) + ");");
    w.line("  " + w.out(0) + " = p.y; " + w.out(1) + " = p.mode;");
    w.line("}");
    return true;
  }
  if (phase == CodePhase::Update) {
    w.line(w.xd(0) + " = " + w.out(0) + "; " + w.xd(1) + " = " + w.out(1) + ";");
    return true;
  }
  return false;
}

void register_backlash(Registry& registry) {
  BlockTypeInfo info;
  info.type = "backlash";
  info.category = "nonlinear";
  info.doc =
      "Gear backlash, the play operator: with up = m (u - CR) and dn = m (u - CL), y = up when up > y_prev (engaged moving up, mode +1), y = dn when dn < y_prev (engaged "
      "moving down, mode -1), otherwise y holds y_prev (dead band, mode 0), except that a gear which has not moved but is still on the edge "
      "it was engaged on (up = y_prev after mode +1, dn = y_prev after mode -1) keeps its mode: `mode` says which way "
      "the driving side pushes the load, 0 once it has left the edge. This holds at every solver stage too, so a "
      "dc_motor fed `mode` feels its load through the whole of each step. The memory (y_prev, mode) "
      "is updated after every accepted solver step (major step), as Simulink's and Xcos's are: the result does "
      "not depend on the control period but does depend on the solver's step, since a reversal of u between "
      "two steps is cut short (by about u''·h²/8; with dopri45 set max_step, which nothing else bounds). At "
      "t = 0, y_prev = `initial`, so y(0) = `initial` only when u(0) keeps it in the dead band (u(0) = 1 with "
      "the defaults gives y(0) = 0.5). With m = 1 it equals Simulink's Backlash block (deadband width CR - CL, "
      "initial output `initial`) fed u - (CR + CL)/2, which is u itself for a band centred at 0. "
      "Baruch et al. (2005), eqs. 17-18, as corrected in SPEC S2.";
  info.inputs = {{"u", "1", "driving angle (motor side)"}};
  info.outputs = {{"y", "1", "driven angle (load side)"}, {"mode", "1", "+1 engaged up, -1 engaged down, 0 in the dead band"}};
  info.params = {
      param("m", ParamType::Number).def(1).positive().doc("slope of the engaged branches (gear ratio at the output)"),
      param("CR", ParamType::Number).def(0.5).doc("right edge of the dead band, in the units of u"),
      param("CL", ParamType::Number).def(-0.5).doc("left edge of the dead band, < CR"),
      param("initial", ParamType::Number).def(0).doc("y_prev at t = 0: the output at t = 0 when u(0) is in the dead band around it"),
  };
  info.factory = make_factory<Backlash>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
