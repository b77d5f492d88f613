#pragma once
// A continuous single-input single-output transfer function, Simulink's Transfer Fcn.
//
//   input: u (1)   output: y (1)   continuous state: x (deg den), zero at t = 0
//     Y(s) / U(s) = (num_0 s^m + ... + num_m) / (den_0 s^n + ... + den_n),  m <= n
//   params: num (vector, default 1), den (vector, required)
//
// Realised in controllable canonical form (continuous/companion.h). u feeds y directly only
// when m = n; a strictly proper one breaks algebraic loops like an integrator.
#include "blockflow/block.h"
#include "blockflow/params.h"
#include "continuous/companion.h"

namespace blockflow::blocks {

class TransferFunction final : public Block {
 public:
  explicit TransferFunction(const Params& params);
  void output(const BlockContext& ctx) const override;
  void derivatives(const BlockContext& ctx, Vector xdot) const override;

 private:
  Companion tf_;
};

}  // namespace blockflow::blocks
