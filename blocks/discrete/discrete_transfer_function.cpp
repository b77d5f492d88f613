#include "discrete/discrete_transfer_function.h"

#include <utility>

#include "block_util.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

DiscreteTransferFunction::DiscreteTransferFunction(const Params& params)
    : tf_(Companion::from(params.vector("num"), params.vector("den"))) {
  add_input("u", 1);
  add_output("y", 1);
  set_discrete_state_size(tf_.order());
  if (tf_.d == 0.0) set_no_direct_feedthrough();
  set_sample_time(discrete_sample_time(params));
}

void DiscreteTransferFunction::output(const BlockContext& ctx) const {
  double y = tf_.state_output(ctx.xd().data());
  if (tf_.d != 0.0) y += tf_.d * ctx.in_scalar(0);  // without feedthrough u is not read
  ctx.out_scalar(0) = y;
}

void DiscreteTransferFunction::update(const BlockContext& ctx, Vector xd) const {
  tf_.step(xd.data(), ctx.in_scalar(0), xd.data());  // in place (companion.h)
}

void register_discrete_transfer_function(Registry& registry) {
  BlockTypeInfo info;
  info.type = "discrete_transfer_function";
  info.category = "discrete";
  info.doc =
      "Y(z)/U(z) = (num_0 z^m + ... + num_m) / (den_0 z^n + ... + den_n), coefficients in descending powers "
      "of z as in Simulink's Discrete Transfer Fcn; m <= n (causal), den_0 != 0, leading zeros of num ignored. "
      "At each hit t_k = offset + k period (s): y(t_k) = C x_k + D u(t_k), then x_(k+1) = A x_k + B u(t_k), "
      "with n discrete states in controllable canonical form, zero at t = 0; y is held between hits and is 0 "
      "before the first. u feeds y directly only when m = n. Example: num [1], den [1, -0.5] gives "
      "y_k = 0.5 y_(k-1) + u_(k-1).";
  info.inputs = {{"u", "1", "input, sampled at the hits"}};
  info.outputs = {{"y", "1", "output, held between hits"}};
  info.params = {
      param("num", ParamType::Vector).def(1).doc("numerator coefficients, highest power of z first"),
      param("den", ParamType::Vector).doc("denominator coefficients, highest power of z first; den_0 != 0"),
      param("period", ParamType::Number).positive().unit("s").doc("sample period"),
      offset_param(),
  };
  info.factory = make_factory<DiscreteTransferFunction>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
