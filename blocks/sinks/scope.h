#pragma once
// Records its inputs. A scope computes nothing: at its hits the simulator hands the values of
// its inputs to the observers (memory, CSV), one column per input element.
//
//   inputs: u1 … un (any widths)   no outputs
//   rate: every major step (no period) or {period, offset}
//   columns: the label of each input, "<label>[0]" … "<label>[w-1]" for a width-w input
//   params: period (s, > 0, optional), offset (s, >= 0, < period, default 0),
//           inputs (integer >= 1, optional; absent: the highest connected uN),
//           labels (strings, optional: one per input; absent: the source, "block.port")
#include <span>
#include <string>
#include <vector>

#include "blockflow/block.h"
#include "blockflow/registry.h"

namespace blockflow::blocks {

class Scope final : public Block {
 public:
  explicit Scope(const BlockConfig& config);
  void output(const BlockContext& ctx) const override;
  // Names the columns, which needs every input's width.
  void resolve_widths(std::span<const int> input_widths) override;
  const std::vector<std::string>* recorded_columns() const override { return &columns_; }

 private:
  std::vector<std::string> labels_;   // one per input
  std::vector<std::string> columns_;  // one per input element, once widths are known
};

}  // namespace blockflow::blocks
