#pragma once
// A sine wave. Continuous by default; with a `period` it is sampled at that period and held in
// between, the way a sine table in a discrete controller would be (no hold block needed).
//
//   output: y (1)        y = bias + amplitude sin(frequency t + phase)
//   params: amplitude (default 1), frequency (rad/s, default 1), phase (rad, default 0),
//           bias (default 0), period (s, optional, > 0: sampled at t = n period)
#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class Sine final : public Block {
 public:
  explicit Sine(const Params& params);
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;

 private:
  double amplitude_, frequency_, phase_, bias_;
};

}  // namespace blockflow::blocks
