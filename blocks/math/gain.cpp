#include "math/gain.h"

#include <utility>

#include "blockflow/codegen.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

Gain::Gain(double k) : k_(k) {
  add_input("u");
  add_output("y");
}

void Gain::output(const BlockContext& ctx) const {
  const double* u = ctx.in(0).data();
  double* y = ctx.out(0).data();
  const int n = ctx.out_width(0);
  if (n == 1) {  // a scalar: without the loop's set-up
    *y = k_ * *u;
    return;
  }
  for (int i = 0; i < n; ++i) y[i] = k_ * u[i];
}

bool Gain::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase != CodePhase::Output) return false;
  for (int i = 0, n = w.out_width(0); i < n; ++i) w.line(w.out(0, i) + " = " + CodeWriter::number(k_) + " * " + w.in(0, i) + ";");
  return true;
}

MatrixGain::MatrixGain(Eigen::MatrixXd k) : k_(std::move(k)) {
  add_input("u", static_cast<int>(k_.cols()));
  add_output("y", static_cast<int>(k_.rows()));
}

void MatrixGain::output(const BlockContext& ctx) const {
  ctx.out(0).noalias() = k_ * ctx.in(0);  // u and y are distinct ports of the signal buffer
}

void register_gain(Registry& registry) {
  BlockTypeInfo info;
  info.type = "gain";
  info.category = "math";
  info.doc =
      "Multiplies by a gain. A number k scales every element: y = k u, y as wide as u. A p x m "
      "matrix K maps: y = K u, with u of width m and y of width p; a vector k = [k1, ..., km] is a 1 x m "
      "matrix, so y = k1 u1 + ... + km um, one number (unlike Simulink's default element-wise K.*u; for "
      "element-wise gains use `product` with a constant vector). Units: those of k times those of u.";
  info.inputs = {{"u", "n, or cols of k", "signal to scale"}};
  info.outputs = {{"y", "n, or rows of k", "k u"}};
  info.params = {param("k", ParamType::Matrix).def(1).doc("gain: a number, or a matrix (array of rows)")};
  info.factory = [](const BlockConfig& c) -> std::unique_ptr<Block> {
    Eigen::MatrixXd k = c.params.matrix("k");
    if (k.rows() == 1 && k.cols() == 1) return std::make_unique<Gain>(k(0, 0));
    return std::make_unique<MatrixGain>(std::move(k));
  };
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
