#include "math/weighted_sum.h"

#include "blockflow/codegen.h"

#include <algorithm>
#include <string>
#include <utility>

#include "blockflow/errors.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

WeightedSum::WeightedSum(const BlockConfig& config) {
  const int n = config.params.has("inputs") ? config.params.integer("inputs")
                                            : std::max(1, config.highest_numbered_input());
  inputs_ = n;
  add_input("w", n);
  for (int i = 1; i <= n; ++i) add_input("u" + std::to_string(i));
  add_output("y");
}

void WeightedSum::resolve_widths(std::span<const int> input_widths) {
  int w = kInheritWidth;
  for (std::size_t i = 1; i < input_widths.size(); ++i) {
    const int x = input_widths[i];
    if (x == kInheritWidth) continue;
    if (w == kInheritWidth) {
      w = x;
    } else if (x != w) {
      std::string list;
      for (std::size_t j = 1; j < input_widths.size(); ++j)
        if (input_widths[j] != kInheritWidth)
          list += (list.empty() ? "" : ", ") + input(static_cast<int>(j)).name + " width " + std::to_string(input_widths[j]);
      throw BlockError("u1 ... uP must have equal widths, got " + list, "connect.width");
    }
  }
  if (w != kInheritWidth) set_output_width(0, w);
}

void WeightedSum::output(const BlockContext& ctx) const {
  // Plain loops: a few numbers each, where Eigen's dynamic-size set-up costs more than the sum.
  double* const y = ctx.out(0).data();
  const int n = ctx.out_width(0);
  const double* const w = ctx.in(0).data();
  if (n == 1) {  // scalars: the same sum without the loops' set-up
    double acc = 0.0 + w[0] * ctx.in_scalar(1);
    for (int i = 2; i <= inputs_; ++i) acc += w[i - 1] * ctx.in_scalar(i);
    *y = acc;
    return;
  }
  // y = 0 + w1 u1 + ..., the first term written (not added to zeros set by a memset call).
  for (int i = 1; i <= inputs_; ++i) {
    const double wi = w[i - 1];
    const double* const u = ctx.in(i).data();
    if (i == 1) {
      for (int j = 0; j < n; ++j) y[j] = 0.0 + wi * u[j];
    } else {
      for (int j = 0; j < n; ++j) y[j] += wi * u[j];
    }
  }
}

// Compiled mode: the same products and additions in the same order as output().
bool WeightedSum::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase != CodePhase::Output) return false;
  for (int j = 0, n = w.out_width(0); j < n; ++j) {
    std::string acc;
    for (int i = 1; i <= inputs_; ++i) {
      const std::string term = "(" + w.in(0, i - 1) + " * " + w.in(i, n == 1 ? 0 : j) + ")";
      acc = i == 1 ? "0.0 + " + term : "(" + acc + ") + " + term;
    }
    w.line(w.out(0, j) + " = " + acc + ";");
  }
  return true;
}

void register_weighted_sum(Registry& registry) {
  BlockTypeInfo info;
  info.type = "weighted_sum";
  info.category = "math";
  info.doc =
      "Weighted sum y = w1 u1 + w2 u2 + ... + wP uP (the fuzzy multi-model's eqs. 11 and 13): w is a vector "
      "of P weights (a fuzzifier's output), u1 ... uP signals of one common width.";
  info.inputs = {{"w", "P", "weights"}, {"u1 ... uP", "n", "signals, all of one width"}};
  info.outputs = {{"y", "n", "the weighted sum"}};
  info.params = {param("inputs", ParamType::Integer)
                     .optional()
                     .min(1)
                     .max(kMaxPortsPerBlock)
                     .doc("number P of weighted inputs; absent: the highest connected uN")};
  info.factory = make_factory<WeightedSum>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
