#include "discrete/zero_order_hold.h"

#include "blockflow/codegen.h"

#include <utility>

#include "block_util.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

ZeroOrderHold::ZeroOrderHold(const Params& params) {
  add_input("u");
  add_output("y");
  set_sample_time(discrete_sample_time(params));
}

void ZeroOrderHold::output(const BlockContext& ctx) const { ctx.out(0) = ctx.in(0); }

bool ZeroOrderHold::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase != CodePhase::Output) return false;
  for (int i = 0, n = w.out_width(0); i < n; ++i) w.line(w.out(0, i) + " = " + w.in(0, i) + ";");
  return true;
}

void register_zero_order_hold(Registry& registry) {
  BlockTypeInfo info;
  info.type = "zero_order_hold";
  info.category = "discrete";
  info.doc =
      "Samples and holds: y(t) = u(t_k) for t in [t_k, t_k+1), at hits t_k = offset + k period "
      "(s). y is as wide as u and in its units. u feeds y directly at each hit.";
  info.inputs = {{"u", "n", "signal to sample"}};
  info.outputs = {{"y", "n", "u at the last hit"}};
  info.params = {param("period", ParamType::Number).positive().unit("s").doc("sample period"),
                 offset_param()};
  info.factory = make_factory<ZeroOrderHold>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
