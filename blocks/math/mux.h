#pragma once
// Stacks its inputs into one vector, u1 first.
//
//   inputs: u1 … un (w1 … wn)   output: y (w1 + … + wn)    y = [u1; u2; …; un]
//   params: inputs (integer >= 1, optional; absent: the highest connected uN)
#include <span>

#include "blockflow/block.h"
#include "blockflow/registry.h"

namespace blockflow::blocks {

class Mux final : public Block {
 public:
  explicit Mux(const BlockConfig& config);
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
  // y's width is the sum, so it is known only once every input's is.
  void resolve_widths(std::span<const int> input_widths) override;
};

}  // namespace blockflow::blocks
