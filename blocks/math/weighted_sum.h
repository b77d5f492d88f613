#pragma once
// weighted_sum: y = Σ_i w_i u_i, the fuzzy multi-model's output (eqs. 11 and 13, SPEC §S8).
//
//   inputs: w (P)          weights (a fuzzifier's output)
//           u1 ... uP      signals of one common width n
//   output: y (n)          rate: inherited, direct feedthrough
//   params: inputs P (optional; absent: the highest connected uN)
#include <span>

#include "blockflow/block.h"
#include "blockflow/registry.h"

namespace blockflow::blocks {

class WeightedSum final : public Block {
 public:
  explicit WeightedSum(const BlockConfig& config);
  void resolve_widths(std::span<const int> input_widths) override;
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;

 private:
  int inputs_ = 1;  // P, the weighted inputs u1 ... uP
};

}  // namespace blockflow::blocks
