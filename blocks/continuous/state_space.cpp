#include "continuous/state_space.h"

#include <string>
#include <utility>

#include "block_util.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

StateSpace::StateSpace(const Params& params)
    : a_(params.matrix("A")),
      b_(params.matrix("B")),
      c_(params.matrix("C")),
      initial_(params.vector("initial")) {
  // The schema already guarantees non-empty matrices; here only the shapes must agree.
  if (a_.rows() != a_.cols()) throw ParamError("A", "expected a square matrix (n x n), got " + shape(a_));
  const Eigen::Index n = a_.rows();
  const std::string n_text = std::to_string(n);
  if (b_.rows() != n) {
    throw ParamError("B", "expected " + n_text + " rows (n x m, A is " + shape(a_) + "), got " + shape(b_));
  }
  if (c_.cols() != n) {
    throw ParamError("C",
                     "expected " + n_text + " columns (p x n, A is " + shape(a_) + "), got " + shape(c_));
  }
  const Eigen::Index m = b_.cols(), p = c_.rows();
  const std::string pm = std::to_string(p) + "x" + std::to_string(m);
  if (params.has("D")) {
    d_ = params.matrix("D");
    if (d_.rows() != p || d_.cols() != m) {
      throw ParamError("D", "expected " + pm + " (rows of C x columns of B), got " + shape(d_));
    }
  } else {
    d_ = Eigen::MatrixXd::Zero(p, m);
  }
  if (initial_.size() != n && initial_.size() != 1) {
    throw ParamError("initial", "expected length " + n_text + " (A is " + shape(a_) + ") or 1, got length " +
                                    std::to_string(initial_.size()));
  }
  feedthrough_ = (d_.array() != 0.0).any();

  add_input("u", static_cast<int>(m));
  add_output("y", static_cast<int>(p));
  set_continuous_state_size(static_cast<int>(n));
  if (!feedthrough_) set_no_direct_feedthrough();
  set_sample_time(SampleTime::continuous());
}

void StateSpace::initialize(Vector x0, Vector /*xd0*/) const { fill_initial(x0, initial_); }

void StateSpace::output(const BlockContext& ctx) const {
  Vector y = ctx.out(0);
  y.noalias() = c_ * ctx.x();
  // Without feedthrough u may not be computed yet at this point of the step: do not read it.
  if (feedthrough_) y.noalias() += d_ * ctx.in(0);
}

void StateSpace::derivatives(const BlockContext& ctx, Vector xdot) const {
  xdot.noalias() = a_ * ctx.x();
  xdot.noalias() += b_ * ctx.in(0);
}

void register_state_space(Registry& registry) {
  BlockTypeInfo info;
  info.type = "state_space";
  info.category = "continuous";
  info.doc =
      "Linear system x' = A x + B u, y = C x + D u, x(0) = initial, with n states, m inputs and p "
      "outputs (A n x n, B n x m, C p x n, D p x m). u feeds y directly only when D is nonzero. "
      "Units follow from the matrices.";
  info.inputs = {{"u", "m (columns of B)", "input vector"}};
  info.outputs = {{"y", "p (rows of C)", "output vector"}};
  info.params = {
      param("A", ParamType::Matrix).doc("state matrix, n x n"),
      param("B", ParamType::Matrix).doc("input matrix, n x m"),
      param("C", ParamType::Matrix).doc("output matrix, p x n"),
      param("D", ParamType::Matrix).optional().doc("feedthrough matrix, p x m; absent: zeros"),
      param("initial", ParamType::Vector).def(0).doc("x(0): length n, or one number for every state"),
  };
  info.factory = make_factory<StateSpace>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
