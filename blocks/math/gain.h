#pragma once
// Multiplies its input by a gain, a number or a matrix.
//
//   scalar k:       input: u (n)          output: y (n)          y = k u  (elementwise)
//   matrix K (p×m): input: u (m = cols)   output: y (p = rows)   y = K u
//   params: k (matrix, default 1; 1x1 is the scalar case)
//
// A 1x1 k keeps the width of u so that one gain block serves scalars and vectors alike; any
// other shape is a linear map whose shape fixes both widths.
#include <Eigen/Dense>

#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class Gain final : public Block {
 public:
  explicit Gain(const Params& params);
  void output(const BlockContext& ctx) const override;

 private:
  Eigen::MatrixXd k_;
  bool scalar_;
};

}  // namespace blockflow::blocks
