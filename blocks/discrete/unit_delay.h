#pragma once
// Delays its input by one sample period: the discrete-time z^-1.
//
//   input: u (n)   output: y (n)   discrete state: xd (n)   rate: {period, offset}
//     y(t_k) = xd_k         xd_{k+1} = u(t_k)         xd_0 = initial
//   params: period (s, > 0, required), offset (s, >= 0, < period, default 0),
//           initial (vector, default 0: length n, or one number for every element)
//
// y depends on the state only (no direct feedthrough), so a unit delay closes a feedback loop
// without making it algebraic. Its width comes from `initial` when that has more than one
// element, otherwise from u.
#include <Eigen/Dense>
#include <span>

#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class UnitDelay final : public Block {
 public:
  explicit UnitDelay(const Params& params);
  void initialize(Vector x0, Vector xd0) const override;
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
  // Before the first hit (offset > 0) the output is already `initial`, as in Simulink.
  void initial_outputs(const BlockContext& ctx) const override { output(ctx); }
  void update(const BlockContext& ctx, Vector xd) const override;
  // Sizes y and the state from u when `initial` did not.
  void resolve_widths(std::span<const int> input_widths) override;

 private:
  Eigen::VectorXd initial_;
};

}  // namespace blockflow::blocks
