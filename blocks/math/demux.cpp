#include "math/demux.h"

#include "blockflow/codegen.h"

#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "block_util.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

namespace {
constexpr int kDefaultOutputs = 2;

std::string join_widths(const std::vector<int>& widths) {
  std::string s;
  for (int w : widths) s += (s.empty() ? "" : ", ") + std::to_string(w);
  return "[" + s + "]";
}
}  // namespace

Demux::Demux(const Params& params) {
  int n = kDefaultOutputs;
  if (params.has("widths")) {
    const Eigen::VectorXd w = params.vector("widths");
    for (Eigen::Index i = 0; i < w.size(); ++i) {
      if (w(i) != std::floor(w(i))) {
        throw ParamError("widths",
                         "expected whole numbers, got " + num(w(i)) + " at index " + std::to_string(i));
      }
      widths_.push_back(static_cast<int>(w(i)));
    }
    n = static_cast<int>(widths_.size());
    if (params.has("outputs") && params.integer("outputs") != n) {
      throw ParamError("outputs", "expected " + std::to_string(n) + " (the length of widths " +
                                      join_widths(widths_) + "), got " +
                                      std::to_string(params.integer("outputs")));
    }
  } else if (params.has("outputs")) {
    n = params.integer("outputs");
  }
  add_input("u");
  outputs_ = n;
  for (int i = 0; i < n; ++i) {
    add_output("y" + std::to_string(i + 1), widths_.empty() ? kInheritWidth : widths_[i]);
  }
}

void Demux::resolve_widths(std::span<const int> input_widths) {
  const int w = input_widths[0];
  if (w == kInheritWidth) return;  // called early to break a width cycle: nothing to check yet
  const int n = num_outputs();
  if (!widths_.empty()) {
    const long long total = std::accumulate(widths_.begin(), widths_.end(), 0LL);
    if (w != total) {
      throw BlockError("input u has width " + std::to_string(w) + "; expected " + std::to_string(total) +
                       ", the sum of widths " + join_widths(widths_));
    }
    return;
  }
  if (w % n != 0) {
    throw BlockError("input u has width " + std::to_string(w) + ", which does not split into " +
                     std::to_string(n) + " equal outputs; expected a multiple of " + std::to_string(n) +
                     " (or give `widths`)");
  }
  for (int i = 0; i < n; ++i) set_output_width(i, w / n);
}

void Demux::output(const BlockContext& ctx) const {
  const double* u = ctx.in(0).data();
  for (int i = 0; i < outputs_; ++i) {
    const int w = ctx.out_width(i);
    double* const y = ctx.out(i).data();
    for (int j = 0; j < w; ++j) y[j] = u[j];
    u += w;
  }
}

bool Demux::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase != CodePhase::Output) return false;
  int at = 0;
  for (int i = 0; i < outputs_; ++i)
    for (int j = 0, width = w.out_width(i); j < width; ++j) w.line(w.out(i, j) + " = " + w.in(0, at++) + ";");
  return true;
}

void register_demux(Registry& registry) {
  BlockTypeInfo info;
  info.type = "demux";
  info.category = "math";
  info.doc =
      "Splits a vector into consecutive pieces: [y1; y2; ...; yn] = u. With `widths`, output i "
      "has width widths[i] and u must be as wide as their sum; otherwise the n = `outputs` pieces "
      "are equal and u's width must be a multiple of n. Elements keep their units.";
  info.inputs = {{"u", "w", "vector to split"}};
  info.outputs = {{"y1 ... yn", "widths[i], or w / n", "consecutive pieces of u"}};
  info.params = {param("outputs", ParamType::Integer)
                     .optional()
                     .min(1)
                     .max(kMaxPortsPerBlock)
                     .doc("number of outputs; absent: the length of widths, or 2"),
                 param("widths", ParamType::Vector)
                     .optional()
                     .min(1)
                     .max(kMaxPortWidth)
                     .max_elements(kMaxPortsPerBlock)
                     .doc("width of each output (whole numbers); absent: equal pieces")};
  info.factory = make_factory<Demux>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
