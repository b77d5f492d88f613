#pragma once
// A value that never changes. Computed once, before t = 0 (sample time constant), so the blocks
// it drives inherit a constant rate unless something else drives them too.
//
//   output: y (length of value)        y = value
//   params: value (vector, in the units of y; default 1)
#include <Eigen/Dense>

#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class Constant final : public Block {
 public:
  explicit Constant(const Params& params);
  void output(const BlockContext& ctx) const override;

 private:
  Eigen::VectorXd value_;
};

}  // namespace blockflow::blocks
