#include "math/sum.h"

#include <algorithm>
#include <string>
#include <utility>

#include "blockflow/codegen.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

Sum::Sum(const BlockConfig& config) {
  std::string signs;
  if (config.params.has("signs")) {
    signs = config.params.string("signs");
    if (signs.empty()) throw ParamError("signs", "expected one '+' or '-' per input, got an empty string");
    for (std::size_t i = 0; i < signs.size(); ++i) {
      if (signs[i] != '+' && signs[i] != '-') {
        throw ParamError("signs", "expected only '+' and '-', got '" + std::string(1, signs[i]) +
                                      "' at position " + std::to_string(i + 1) + " of \"" + signs + "\"");
      }
    }
  } else {
    signs.assign(static_cast<std::size_t>(std::max(1, config.highest_numbered_input())), '+');
  }
  for (std::size_t i = 0; i < signs.size(); ++i) {
    add_input("u" + std::to_string(i + 1));
    signs_.push_back(signs[i] == '+' ? 1.0 : -1.0);
  }
  // One input: the sum of its elements, one number (Simulink's and Xcos's collapse).
  if (signs_.size() == 1) add_output("y", 1);
  else add_output("y");
}

void Sum::resolve_widths(std::span<const int> input_widths) {
  if (signs_.size() == 1) return;  // y is one number, whatever u's width
  resolve_elementwise_widths(input_widths, /*scalar_expansion=*/true);
}

// Plain loops: the signals are mostly scalars, where Eigen's dynamic-size expressions cost more
// than the additions. The same operations in the same order: y = 0 + s1 u1 + s2 u2 + ..., the
// first term written rather than added to zeros set first (a call of memset for one number).
// 0.0 + s1 u1 is kept as it is: it makes a -0 term +0, as the sum from 0 does.
void Sum::output(const BlockContext& ctx) const {
  double* y = ctx.out(0).data();
  const int n = ctx.out_width(0);
  const int inputs = static_cast<int>(signs_.size());
  if (inputs == 1) {  // one input: s (u_1 + ... + u_w), one number, the elements added in order
    const double s = signs_[0];
    const double* u = ctx.in(0).data();
    double acc = 0.0 + s * u[0];
    for (int j = 1, w = ctx.in_width(0); j < w; ++j) acc += s * u[j];
    *y = acc;
    return;
  }
  if (n == 1) {  // scalars (every input then has width 1): the same sum without the loops' set-up
    double acc = 0.0 + signs_[0] * ctx.in_scalar(0);
    for (int i = 1; i < inputs; ++i) acc += signs_[i] * ctx.in_scalar(i);
    *y = acc;
    return;
  }
  for (int i = 0; i < inputs; ++i) {  // one sign per input
    const double s = signs_[i];
    const double* u = ctx.in(i).data();
    const int step = ctx.in_width(i) == n ? 1 : 0;  // width 1, expanded
    if (i == 0) {
      for (int j = 0; j < n; ++j) y[j] = 0.0 + s * u[j * step];
    } else {
      for (int j = 0; j < n; ++j) y[j] += s * u[j * step];
    }
  }
}

// Compiled mode: the same additions in the same order as output(), each from 0.0 + the first
// term (so that a sum of -0.0 terms is +0.0, as there).
bool Sum::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase != CodePhase::Output) return false;
  const int n = w.out_width(0);
  const int inputs = static_cast<int>(signs_.size());
  const auto term = [&](int i, int j) { return "(" + CodeWriter::number(signs_[i]) + " * " + w.in(i, j) + ")"; };
  if (inputs == 1) {
    std::string acc = "0.0 + " + term(0, 0);
    for (int j = 1, width = w.in_width(0); j < width; ++j) acc = "(" + acc + ") + " + term(0, j);
    w.line(w.out(0) + " = " + acc + ";");
    return true;
  }
  for (int j = 0; j < n; ++j) {
    std::string acc;
    for (int i = 0; i < inputs; ++i) {
      const int e = w.in_width(i) == n ? j : 0;  // width 1, expanded
      acc = i == 0 ? "0.0 + " + term(i, e) : "(" + acc + ") + " + term(i, e);
    }
    w.line(w.out(0, j) + " = " + acc + ";");
  }
  return true;
}

void register_sum(Registry& registry) {
  BlockTypeInfo info;
  info.type = "sum";
  info.category = "math";
  info.doc =
      "Adds and subtracts its inputs: y = s1 u1 + s2 u2 + ... with s_i the i-th character of "
      "`signs`. Inputs all of one width n, or of width 1, which is added to every element. With one "
      "input (one sign) it adds that input's elements: y = s1 (u1[1] + ... + u1[w]), one number, as "
      "Simulink's and Xcos's sum blocks collapse a single vector input (a scalar passes through, times s1). All "
      "inputs share the units of y.";
  info.inputs = {{"u1 ... un", "n or 1", "one input per sign"}};
  info.outputs = {{"y", "n (1 with one input)", "the signed sum"}};
  info.params = {param("signs", ParamType::String)
                     .optional()
                     .doc("one '+' or '-' per input, e.g. \"+-\"; absent: all '+', one per connected input")};
  info.factory = make_factory<Sum>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
