#include "neural/indirect_control.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "builtin_blocks.h"

namespace blockflow::blocks {

IndirectControl::IndirectControl(const Params& p)
    : tangent_(p.string("law") == "tangent"),
      gamma_(p.number("gamma")),
      g_min_(p.number("g_min")),
      y_clip_(p.number("y_clip")) {
  add_input("r_next", 1);
  add_input("r", 1);
  add_input("y", 1);
  add_input("g", 1);
  add_input("vf", 1);
  add_output("u", 1);
  add_output("g", 1);
}

void IndirectControl::output(const BlockContext& ctx) const {
  const double r_next = ctx.in_scalar(0), r = ctx.in_scalar(1), y = ctx.in_scalar(2);
  double g = ctx.in_scalar(3);
  const double vf = ctx.in_scalar(4);
  if (std::fabs(g) < g_min_) g = g < 0.0 ? -g_min_ : g_min_;
  const double y_star = r_next - gamma_ * (r - y);
  const double target = tangent_ ? std::atanh(std::clamp(y_star, -y_clip_, y_clip_)) : y_star;
  ctx.out_scalar(0) = (target - vf) / g;
  ctx.out_scalar(1) = g;
}

void register_indirect_control(Registry& registry) {
  BlockTypeInfo info;
  info.type = "indirect_control";
  info.category = "neural";
  info.doc =
      "Indirect adaptive law, eq. 14 (SPEC S10), for one local model: y* = r_next - gamma (r - y), "
      "u = (atanh(clip(y*, +-y_clip)) - vf) / g (law = tangent, eq. 14') or u = (y* - vf) / g (law = linear, "
      "eq. 14 as printed), with |g| raised to g_min keeping its sign (sgn 0 = +1). The error e = r - y then "
      "contracts as e(k+1) = gamma e(k). The paper's printed sign is gamma = -0.5.";
  info.inputs = {{"r_next", "1", "reference at the next sample r(k+1), normalised"},
                 {"r", "1", "reference r(k), normalised"},
                 {"y", "1", "the local model's output y^(k) (rtnn_identifier.y)"},
                 {"g", "1", "one-step input gain (rtnn_identifier.g)"},
                 {"vf", "1", "free response (rtnn_identifier.vf)"}};
  info.outputs = {{"u", "1", "normalised control u_n(k)"}, {"g", "1", "the gain used, after the g_min guard"}};
  info.params = {
      param("law", ParamType::String).def("tangent").one_of({"tangent", "linear"})
          .doc("tangent: eq. 14' (inverts the tanh layers); linear: eq. 14 as printed"),
      param("gamma", ParamType::Number).def(0.5).min(-0.999).max(0.999).doc("error contraction per step"),
      param("g_min", ParamType::Number).def(0.01).positive().doc("smallest |g| divided by"),
      param("y_clip", ParamType::Number).def(0.99).positive().max(1.0, true)
          .doc("y* is clipped to +-y_clip before atanh (tangent law)"),
  };
  info.factory = make_factory<IndirectControl>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
