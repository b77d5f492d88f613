#pragma once
// Multiplies and divides its inputs elementwise, one operator per input.
//
//   inputs: u1 … un (n, or 1: expanded)   output: y (n)    y = 1 op1 u1 op2 u2 … opn un
//   params: ops (string of '*' and '/', optional; absent: "*" for each connected input)
//
// Starting from 1 makes a leading '/' the reciprocal (ops "/" gives y = 1/u1) and a single '*'
// the identity. A zero divisor gives Inf or NaN, which the simulator stops the run on.
#include <span>
#include <string>

#include "blockflow/block.h"
#include "blockflow/registry.h"

namespace blockflow::blocks {

class Product final : public Block {
 public:
  explicit Product(const BlockConfig& config);
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
  // Like the default, but a width-1 input is expanded to the common width.
  void resolve_widths(std::span<const int> input_widths) override;

 private:
  std::string ops_;  // '*' or '/' per input
};

}  // namespace blockflow::blocks
