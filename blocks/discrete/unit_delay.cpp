#include "discrete/unit_delay.h"

#include "blockflow/codegen.h"

#include <utility>

#include "block_util.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

UnitDelay::UnitDelay(const Params& params) : initial_(params.vector("initial")) {
  const int width = width_from_initial(initial_);
  add_input("u", width);
  add_output("y", width);
  if (width != kInheritWidth) set_discrete_state_size(width);
  set_no_direct_feedthrough();
  set_sample_time(discrete_sample_time(params));
}

void UnitDelay::resolve_widths(std::span<const int> input_widths) {
  if (output_port(0).width != kInheritWidth || input_widths[0] == kInheritWidth) return;
  set_output_width(0, input_widths[0]);
  set_discrete_state_size(input_widths[0]);
}

void UnitDelay::initialize(Vector /*x0*/, Vector xd0) const { fill_initial(xd0, initial_); }

void UnitDelay::output(const BlockContext& ctx) const { ctx.out(0) = ctx.xd(); }

void UnitDelay::update(const BlockContext& ctx, Vector xd) const { xd = ctx.in(0); }

bool UnitDelay::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase == CodePhase::Output) {
    for (int i = 0, n = w.out_width(0); i < n; ++i) w.line(w.out(0, i) + " = " + w.xd(i) + ";");
    return true;
  }
  if (phase == CodePhase::Update) {
    for (int i = 0, n = w.in_width(0); i < n; ++i) w.line(w.xd(i) + " = " + w.in(0, i) + ";");
    return true;
  }
  return false;
}

void register_unit_delay(Registry& registry) {
  BlockTypeInfo info;
  info.type = "unit_delay";
  info.category = "discrete";
  info.doc =
      "Delays by one sample: at each hit t_k = offset + k period (s), y(t_k) = u(t_(k-1)), and "
      "y(t_0) = initial, and y = initial before t_0 too when offset > 0; y is held between hits. The output depends on the state only, so the "
      "block breaks algebraic loops. Width from `initial` when it has several elements, else from u. "
      "Blocks that inherit its rate (a gain after it) run at its hits only, so before the first hit (offset > 0) "
      "they output 0, not a function of `initial`.";
  info.inputs = {{"u", "n", "signal to delay"}};
  info.outputs = {{"y", "n", "u one sample ago"}};
  info.params = {param("period", ParamType::Number).positive().unit("s").doc("sample period"),
                 offset_param(),
                 param("initial", ParamType::Vector)
                     .def(0)
                     .doc("output until the first sample has passed; one number applies to every element")};
  info.factory = make_factory<UnitDelay>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
