#pragma once
// Splits its input vector into consecutive pieces, y1 first.
//
//   input: u (w)   outputs: y1 … yn    [y1; y2; …; yn] = u
//   params: outputs (integer >= 1, optional; default 2, or the length of widths)
//           widths (vector of integers >= 1, optional): the width of each output; u must be
//           exactly as wide as their sum. Absent: n equal pieces of w / n, w a multiple of n.
#include <span>
#include <vector>

#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class Demux final : public Block {
 public:
  explicit Demux(const Params& params);
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
  // Checks u's width against the split and sizes equal pieces.
  void resolve_widths(std::span<const int> input_widths) override;

 private:
  std::vector<int> widths_;  // empty: equal pieces
  int outputs_ = 0;
};

}  // namespace blockflow::blocks
