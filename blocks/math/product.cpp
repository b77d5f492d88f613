#include "math/product.h"

#include "blockflow/codegen.h"

#include <algorithm>
#include <utility>

#include "builtin_blocks.h"

namespace blockflow::blocks {

Product::Product(const BlockConfig& config) {
  if (config.params.has("ops")) {
    ops_ = config.params.string("ops");
    if (ops_.empty()) throw ParamError("ops", "expected one '*' or '/' per input, got an empty string");
    for (std::size_t i = 0; i < ops_.size(); ++i) {
      if (ops_[i] != '*' && ops_[i] != '/') {
        throw ParamError("ops", "expected only '*' and '/', got '" + std::string(1, ops_[i]) +
                                    "' at position " + std::to_string(i + 1) + " of \"" + ops_ + "\"");
      }
    }
  } else {
    ops_.assign(static_cast<std::size_t>(std::max(1, config.highest_numbered_input())), '*');
  }
  for (std::size_t i = 0; i < ops_.size(); ++i) add_input("u" + std::to_string(i + 1));
  // One input: the product of its elements, one number (Simulink's and Xcos's collapse).
  if (ops_.size() == 1) add_output("y", 1);
  else add_output("y");
}

void Product::resolve_widths(std::span<const int> input_widths) {
  if (ops_.size() == 1) return;  // y is one number, whatever u's width
  resolve_elementwise_widths(input_widths, /*scalar_expansion=*/true);
}

// Plain loops, as in Sum: the same operations in the same order as Eigen's, without its
// dynamic-size set-up for what are mostly scalars.
void Product::output(const BlockContext& ctx) const {
  double* y = ctx.out(0).data();
  const int n = ctx.out_width(0);
  // y = 1 op1 u1 op2 u2 ...: the first operation written, not applied to ones set first
  // (1 * u is u, to the bit).
  const int inputs = static_cast<int>(ops_.size());
  if (inputs == 1) {  // one input, collapsed: u[1] u[2] ... u[w], or ((1 / u[1]) / u[2]) ... / u[w]
    const double* u = ctx.in(0).data();
    double acc = ops_[0] == '*' ? u[0] : 1.0 / u[0];
    for (int j = 1, w = ctx.in_width(0); j < w; ++j) {
      if (ops_[0] == '*') acc *= u[j];
      else acc /= u[j];
    }
    *y = acc;
    return;
  }
  if (n == 1) {  // scalars (every input then has width 1): the same operations without the loops' set-up
    double acc = ops_[0] == '*' ? ctx.in_scalar(0) : 1.0 / ctx.in_scalar(0);
    for (int i = 1; i < inputs; ++i) {
      if (ops_[i] == '*') acc *= ctx.in_scalar(i);
      else acc /= ctx.in_scalar(i);
    }
    *y = acc;
    return;
  }
  for (int i = 0; i < inputs; ++i) {  // one op per input
    const double* u = ctx.in(i).data();
    const int step = ctx.in_width(i) != n ? 0 : 1;  // width 1, expanded
    if (i == 0) {
      if (ops_[i] == '*') {
        for (int j = 0; j < n; ++j) y[j] = u[j * step];
      } else {
        for (int j = 0; j < n; ++j) y[j] = 1.0 / u[j * step];
      }
    } else if (ops_[i] == '*') {
      for (int j = 0; j < n; ++j) y[j] *= u[j * step];
    } else {
      for (int j = 0; j < n; ++j) y[j] /= u[j * step];
    }
  }
}

// Compiled mode: the same operations in the same order as output().
bool Product::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase != CodePhase::Output) return false;
  const int n = w.out_width(0);
  const int inputs = static_cast<int>(ops_.size());
  const auto apply = [](const std::string& acc, char op, const std::string& u) {
    return acc.empty() ? (op == '*' ? u : "1.0 / " + u) : "(" + acc + ") " + op + " " + u;
  };
  if (inputs == 1) {
    std::string acc;
    for (int j = 0, width = w.in_width(0); j < width; ++j) acc = apply(acc, ops_[0], w.in(0, j));
    w.line(w.out(0) + " = " + acc + ";");
    return true;
  }
  for (int j = 0; j < n; ++j) {
    std::string acc;
    for (int i = 0; i < inputs; ++i) acc = apply(acc, ops_[i], w.in(i, w.in_width(i) == n ? j : 0));
    w.line(w.out(0, j) + " = " + acc + ";");
  }
  return true;
}

void register_product(Registry& registry) {
  BlockTypeInfo info;
  info.type = "product";
  info.category = "math";
  info.doc =
      "Multiplies and divides elementwise: y = 1 op1 u1 op2 u2 ... with op_i the i-th character "
      "of `ops`, '*' or '/'. Inputs all of one width n, or of width 1, which applies to every element. With "
      "one input (one operator) it collapses that input's elements into one number, as Simulink's and Xcos's "
      "product blocks do: '*' gives u1[1] u1[2] ... u1[w], '/' gives ((1 / u1[1]) / u1[2]) ... / u1[w], so "
      "ops \"/\" on a scalar is 1/u1 (for an elementwise 1/u of a vector, divide a constant 1: ops \"*/\"). "
      "Units: the product of the inputs' units. A division by 0 gives an "
      "infinite or NaN output, which stops the run (run.nonfinite, exit 3, naming this block and the time) "
      "where Simulink would carry Inf or NaN on.";
  info.inputs = {{"u1 ... un", "n or 1", "one input per operator"}};
  info.outputs = {{"y", "n (1 with one input)", "the product"}};
  info.params = {param("ops", ParamType::String)
                     .optional()
                     .doc("one '*' or '/' per input, e.g. \"*/\"; absent: all '*', one per connected input")};
  info.factory = make_factory<Product>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
