#pragma once
// Integrates its input over time.
//
//   input: u (n)   output: y (n)   continuous state: x (n)
//     x' = u         y = x          x(0) = initial
//   params: initial (vector, default 0: length n, or one number for every element)
//
// y depends on the state only (no direct feedthrough), so an integrator closes a feedback loop
// without making it algebraic. Units of y: those of u times s. Width from `initial` when it has
// more than one element, otherwise from u.
#include <Eigen/Dense>
#include <span>

#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class Integrator final : public Block {
 public:
  explicit Integrator(const Params& params);
  void initialize(Vector x0, Vector xd0) const override;
  void output(const BlockContext& ctx) const override;
  void derivatives(const BlockContext& ctx, Vector xdot) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
  // Sizes y and the state from u when `initial` did not.
  void resolve_widths(std::span<const int> input_widths) override;

 private:
  Eigen::VectorXd initial_;
};

}  // namespace blockflow::blocks
