#pragma once
// Simulation time as a signal.
//
//   output: y (1)        y = t  (s)
//   params: none
#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class Clock final : public Block {
 public:
  explicit Clock(const Params& params);
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
};

}  // namespace blockflow::blocks
