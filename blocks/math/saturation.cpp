#include "math/saturation.h"

#include <algorithm>
#include <utility>

#include "block_util.h"
#include "blockflow/codegen.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

Saturation::Saturation(const Params& params)
    : lower_(params.number("lower")), upper_(params.number("upper")) {
  if (lower_ > upper_) {
    throw ParamError("upper", "expected upper >= lower (" + num(lower_) + "), got " + num(upper_));
  }
  add_input("u");
  add_output("y");
}

void Saturation::output(const BlockContext& ctx) const {
  // A plain loop (a few numbers, where Eigen's dynamic-size set-up costs more), with
  // std::max and std::min as Eigen's cwiseMax and cwiseMin apply them (a NaN stays NaN).
  const double* const u = ctx.in(0).data();
  double* const y = ctx.out(0).data();
  for (int i = 0, n = ctx.out_width(0); i < n; ++i) y[i] = std::min(std::max(u[i], lower_), upper_);
}

bool Saturation::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase != CodePhase::Output) return false;
  w.prelude("<algorithm>", "#include <algorithm>");
  for (int i = 0, n = w.out_width(0); i < n; ++i)
    w.line(w.out(0, i) + " = std::min(std::max(" + w.in(0, i) + ", " + CodeWriter::number(lower_) + "), " +
           CodeWriter::number(upper_) + ");");
  return true;
}

void register_saturation(Registry& registry) {
  BlockTypeInfo info;
  info.type = "saturation";
  info.category = "math";
  info.doc =
      "Limits each element to [lower, upper]: y = min(max(u, lower), upper). The limits are in the "
      "units of u; lower must not exceed upper.";
  info.inputs = {{"u", "n", "signal to limit"}};
  info.outputs = {{"y", "n", "u clipped to [lower, upper]"}};
  info.params = {param("lower", ParamType::Number).def(-1).doc("lower limit"),
                 param("upper", ParamType::Number).def(1).doc("upper limit, >= lower")};
  info.factory = make_factory<Saturation>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
