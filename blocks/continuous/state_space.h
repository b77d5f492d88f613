#pragma once
// A linear time-invariant system in state-space form.
//
//   input: u (m)   output: y (p)   continuous state: x (n)
//     x' = A x + B u        y = C x + D u        x(0) = initial
//   params: A (n×n, required), B (n×m, required), C (p×n, required), D (p×m, default zeros),
//           initial (vector, default 0: length n, or one number for every state)
//
// u feeds y directly only when D has a nonzero entry; a strictly proper system (D = 0) breaks
// algebraic loops like an integrator does. Units follow from the matrices.
#include <Eigen/Dense>

#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class StateSpace final : public Block {
 public:
  explicit StateSpace(const Params& params);
  void initialize(Vector x0, Vector xd0) const override;
  void output(const BlockContext& ctx) const override;
  void derivatives(const BlockContext& ctx, Vector xdot) const override;

 private:
  Eigen::MatrixXd a_, b_, c_, d_;
  Eigen::VectorXd initial_;
  bool feedthrough_;
};

}  // namespace blockflow::blocks
