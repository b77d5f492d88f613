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

// A number k. The factory of "gain" makes this one for a 1x1 k and a MatrixGain otherwise, so that
// the common case is one multiplication on one member, next to the object's start in memory.
class Gain final : public Block {
 public:
  explicit Gain(double k);
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;

 private:
  double k_;
};

// A p x m matrix K: y = K u.
class MatrixGain final : public Block {
 public:
  explicit MatrixGain(Eigen::MatrixXd k);
  void output(const BlockContext& ctx) const override;

 private:
  Eigen::MatrixXd k_;
};

}  // namespace blockflow::blocks
