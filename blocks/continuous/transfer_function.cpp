#include "continuous/transfer_function.h"

#include <utility>

#include "builtin_blocks.h"

namespace blockflow::blocks {

TransferFunction::TransferFunction(const Params& params)
    : tf_(Companion::from(params.vector("num"), params.vector("den"))) {
  add_input("u", 1);
  add_output("y", 1);
  set_continuous_state_size(tf_.order());
  if (tf_.d == 0.0) set_no_direct_feedthrough();
  set_sample_time(SampleTime::continuous());
}

void TransferFunction::output(const BlockContext& ctx) const {
  double y = tf_.state_output(ctx.x().data());
  // Without feedthrough u may not be computed yet at this point of the step: do not read it.
  if (tf_.d != 0.0) y += tf_.d * ctx.in_scalar(0);
  ctx.out_scalar(0) = y;
}

void TransferFunction::derivatives(const BlockContext& ctx, Vector xdot) const {
  tf_.step(ctx.x().data(), ctx.in_scalar(0), xdot.data());
}

void register_transfer_function(Registry& registry) {
  BlockTypeInfo info;
  info.type = "transfer_function";
  info.category = "continuous";
  info.doc =
      "Y(s)/U(s) = (num_0 s^m + ... + num_m) / (den_0 s^n + ... + den_n), coefficients in descending powers "
      "of s as in Simulink's Transfer Fcn and MATLAB's tf; m <= n (proper), den_0 != 0, leading zeros of num "
      "ignored. n continuous states in controllable canonical form, all zero at t = 0 (so y(0) = num_0/den_0 "
      "u(0) when m = n, else 0). u feeds y directly only when m = n. Example: num [1], den [0.5, 1] is a "
      "first-order lag with time constant 0.5 s.";
  info.inputs = {{"u", "1", "input"}};
  info.outputs = {{"y", "1", "output"}};
  info.params = {
      param("num", ParamType::Vector).def(1).doc("numerator coefficients, highest power of s first"),
      param("den", ParamType::Vector).doc("denominator coefficients, highest power of s first; den_0 != 0"),
  };
  info.factory = make_factory<TransferFunction>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
