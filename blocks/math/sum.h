#pragma once
// Adds and subtracts its inputs, one sign per input.
//
//   inputs: u1 … un (n, or 1: expanded)   output: y (n)    y = s1 u1 + s2 u2 + … + sn un
//   params: signs (string of '+' and '-', optional; absent: "+" for each connected input)
//
// A width-1 input is added to every element, so "x - 1" needs no constant vector.
#include <span>
#include <vector>

#include "blockflow/block.h"
#include "blockflow/registry.h"

namespace blockflow::blocks {

class Sum final : public Block {
 public:
  explicit Sum(const BlockConfig& config);
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
  // Like the default, but a width-1 input is expanded to the common width.
  void resolve_widths(std::span<const int> input_widths) override;

 private:
  std::vector<double> signs_;  // +1 or -1 per input
};

}  // namespace blockflow::blocks
