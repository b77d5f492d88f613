#pragma once
// A discrete single-input single-output transfer function, Simulink's Discrete Transfer Fcn.
//
//   input: u (1)   output: y (1)   discrete state: x (deg den), zero at t = 0
//     Y(z) / U(z) = (num_0 z^m + ... + num_m) / (den_0 z^n + ... + den_n),  m <= n
//   params: num (vector, default 1), den (vector, required), period (s), offset (s, default 0)
//
// At each hit t_k: y(t_k) = C x_k + D u(t_k), then x_(k+1) = A x_k + B u(t_k), in controllable
// canonical form (continuous/companion.h); y is held between hits. u feeds y directly only when
// m = n.
#include "blockflow/block.h"
#include "blockflow/params.h"
#include "continuous/companion.h"

namespace blockflow::blocks {

class DiscreteTransferFunction final : public Block {
 public:
  explicit DiscreteTransferFunction(const Params& params);
  void output(const BlockContext& ctx) const override;
  void update(const BlockContext& ctx, Vector xd) const override;

 private:
  Companion tf_;
};

}  // namespace blockflow::blocks
