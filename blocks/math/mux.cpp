#include "math/mux.h"

#include "blockflow/codegen.h"

#include <algorithm>
#include <string>
#include <utility>

#include "builtin_blocks.h"

namespace blockflow::blocks {

Mux::Mux(const BlockConfig& config) {
  const int n = config.params.has("inputs") ? config.params.integer("inputs")
                                            : std::max(1, config.highest_numbered_input());
  for (int i = 1; i <= n; ++i) add_input("u" + std::to_string(i));
  add_output("y");
}

void Mux::resolve_widths(std::span<const int> input_widths) {
  int total = 0;
  for (int w : input_widths) {
    if (w == kInheritWidth) return;  // called early to break a width cycle: nothing to say yet
    total += w;
  }
  set_output_width(0, total);
}

void Mux::output(const BlockContext& ctx) const {
  Vector y = ctx.out(0);
  int at = 0;
  for (int i = 0; i < num_inputs(); ++i) {
    const int w = ctx.in_width(i);
    y.segment(at, w) = ctx.in(i);
    at += w;
  }
}

bool Mux::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase != CodePhase::Output) return false;
  int at = 0;
  for (int i = 0; i < num_inputs(); ++i)
    for (int j = 0, width = w.in_width(i); j < width; ++j) w.line(w.out(0, at++) + " = " + w.in(i, j) + ";");
  return true;
}

void register_mux(Registry& registry) {
  BlockTypeInfo info;
  info.type = "mux";
  info.category = "math";
  info.doc =
      "Concatenates its inputs into one vector: y = [u1; u2; ...; un], u1 first, y as wide as all "
      "inputs together. Elements keep their units.";
  info.inputs = {{"u1 ... un", "any", "signals to stack"}};
  info.outputs = {{"y", "sum of the input widths", "the stacked vector"}};
  info.params = {param("inputs", ParamType::Integer)
                     .optional()
                     .min(1)
                     .max(kMaxPortsPerBlock)
                     .doc("number of inputs; absent: the highest connected uN")};
  info.factory = make_factory<Mux>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
