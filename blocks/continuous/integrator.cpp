#include "continuous/integrator.h"

#include <utility>

#include "block_util.h"
#include "blockflow/codegen.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

Integrator::Integrator(const Params& params) : initial_(params.vector("initial")) {
  const int width = width_from_initial(initial_);
  add_input("u", width);
  add_output("y", width);
  if (width != kInheritWidth) set_continuous_state_size(width);
  set_no_direct_feedthrough();
  set_sample_time(SampleTime::continuous());
}

void Integrator::resolve_widths(std::span<const int> input_widths) {
  if (output_port(0).width != kInheritWidth || input_widths[0] == kInheritWidth) return;
  set_output_width(0, input_widths[0]);
  set_continuous_state_size(input_widths[0]);
}

void Integrator::initialize(Vector x0, Vector /*xd0*/) const { fill_initial(x0, initial_); }

void Integrator::output(const BlockContext& ctx) const { ctx.out(0) = ctx.x(); }

void Integrator::derivatives(const BlockContext& ctx, Vector xdot) const { xdot = ctx.in(0); }

bool Integrator::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase == CodePhase::Output) {
    for (int i = 0, n = w.out_width(0); i < n; ++i) w.line(w.out(0, i) + " = " + w.x(i) + ";");
    return true;
  }
  if (phase == CodePhase::Derivatives) {
    for (int i = 0, n = w.in_width(0); i < n; ++i) w.line(w.xdot(i) + " = " + w.in(0, i) + ";");
    return true;
  }
  return false;
}

void register_integrator(Registry& registry) {
  BlockTypeInfo info;
  info.type = "integrator";
  info.category = "continuous";
  info.doc =
      "Integrates over time: x' = u, y = x, x(0) = initial; y has the units of u times s. The "
      "output depends on the state only, so the block breaks algebraic loops. Width from "
      "`initial` when it has several elements, else from u.";
  info.inputs = {{"u", "n", "rate of change of y"}};
  info.outputs = {{"y", "n", "the integral of u plus initial"}};
  info.params = {
      param("initial", ParamType::Vector).def(0).doc("value at t = 0; one number applies to every element")};
  info.factory = make_factory<Integrator>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
