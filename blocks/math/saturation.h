#pragma once
// Clips its input to [lower, upper], elementwise.
//
//   input: u (n)   output: y (n)    y = min(max(u, lower), upper)
//   params: lower (default -1), upper (default 1), lower <= upper; in the units of u
#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class Saturation final : public Block {
 public:
  explicit Saturation(const Params& params);
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;

 private:
  double lower_, upper_;
};

}  // namespace blockflow::blocks
