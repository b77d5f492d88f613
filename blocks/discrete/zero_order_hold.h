#pragma once
// Samples its input at a fixed rate and holds it: the analog-to-digital boundary of a diagram.
//
//   input: u (n)   output: y (n)   rate: {period, offset}
//     y(t) = u(t_k)  for t in [t_k, t_k+1),  t_k = offset + k period
//   params: period (s, > 0, required), offset (s, >= 0, < period, default 0)
//
// There is no state: the engine calls output() of a discrete block only at its hits and holds
// the value in between, so y = u at the hit *is* sample and hold. u feeds y directly (the
// sample is the value of u at the same instant t_k). Before the first hit (offset > 0) y is
// the engine's initial signal value, 0.
#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class ZeroOrderHold final : public Block {
 public:
  explicit ZeroOrderHold(const Params& params);
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
};

}  // namespace blockflow::blocks
