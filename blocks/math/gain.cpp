#include "math/gain.h"

#include <utility>

#include "builtin_blocks.h"

namespace blockflow::blocks {

Gain::Gain(const Params& params) : k_(params.matrix("k")), scalar_(k_.rows() == 1 && k_.cols() == 1) {
  if (scalar_) {
    add_input("u");
    add_output("y");
  } else {
    add_input("u", static_cast<int>(k_.cols()));
    add_output("y", static_cast<int>(k_.rows()));
  }
}

void Gain::output(const BlockContext& ctx) const {
  if (scalar_) {
    ctx.out(0) = k_(0, 0) * ctx.in(0);
  } else {
    ctx.out(0).noalias() = k_ * ctx.in(0);  // u and y are distinct ports of the signal buffer
  }
}

void register_gain(Registry& registry) {
  BlockTypeInfo info;
  info.type = "gain";
  info.category = "math";
  info.doc =
      "Multiplies by a gain. A number k scales every element: y = k u, y as wide as u. A p x m "
      "matrix K maps: y = K u, with u of width m and y of width p. Units: those of k times those of u.";
  info.inputs = {{"u", "n, or cols of k", "signal to scale"}};
  info.outputs = {{"y", "n, or rows of k", "k u"}};
  info.params = {param("k", ParamType::Matrix).def(1).doc("gain: a number, or a matrix (array of rows)")};
  info.factory = make_factory<Gain>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
