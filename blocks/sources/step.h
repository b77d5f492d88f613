#pragma once
// A step that switches once, at `time`. Its output is piecewise constant, so it runs "fixed in
// minor step": computed at major steps and held during a solver's stages, and next_time_event()
// makes the simulator land a major step exactly on the switch. An integrator downstream thus
// integrates `before` up to `time` and `after` from it, never a blend of both inside one step.
//
//   output: y (1)        y = before  for t <  time
//                        y = after   for t >= time
//   params: time (s, default 1), before (default 0), after (default 1)
#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class Step final : public Block {
 public:
  explicit Step(const Params& params);
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
  double next_time_event(double t) const override;

 private:
  double time_, before_, after_;
};

}  // namespace blockflow::blocks
