#pragma once
// Records its inputs. A scope computes nothing: at its hits the simulator hands the values of
// its inputs to the observers (memory, CSV), one column per input element.
//
//   inputs: u1 … un (any widths)   no outputs
//   rate: every major step (no period) or {period, offset}
//   columns: the label of each input, "<label>[0]" … "<label>[w-1]" for a width-w input
//   params: period (s, > 0, optional), offset (s, >= 0, < period, default 0),
//           inputs (integer >= 1, optional; absent: the highest connected uN),
//           labels (strings, optional: one per input; absent: the source, "block.port"),
//           plots (array of plot objects, optional: images the CLI renders after the run)
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "blockflow/block.h"
#include "blockflow/registry.h"

namespace blockflow::blocks {

// One image of a scope's signals, from one entry of its `plots` parameter. The block only
// checks and keeps it (blocks do no I/O); `blockflow run` writes a gnuplot script for it beside
// the scope's CSV and renders it (docs/diagram-format.md#plots).
struct ScopePlot {
  std::string file;                  // relative to the output folder: "name.png", "plots/name.svg"
  std::string title;                 // default: the scope id
  std::string xlabel = "time (s)";
  std::string ylabel = "value";
  std::optional<double> from, to;    // time window (s); either end may be open
  std::vector<std::string> signals;  // column names, in legend order; all columns unless given
  bool svg() const;                  // by the extension of `file`; png otherwise
  std::string script() const;        // `file` with its extension replaced by ".gp"
};

// At most this many plots per scope (each is one gnuplot run after the simulation).
inline constexpr int kMaxPlotsPerScope = 100;

class Scope final : public Block {
 public:
  explicit Scope(const BlockConfig& config);
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
  // Names the columns, which needs every input's width.
  void resolve_widths(std::span<const int> input_widths) override;
  const std::vector<std::string>* recorded_columns() const override { return &columns_; }
  // The checked `plots`, each with its signals filled in once the columns are known.
  const std::vector<ScopePlot>& plots() const { return plots_; }

 private:
  std::vector<std::string> labels_;   // one per input
  bool labels_given_ = false;          // labels_ from the `labels` parameter (not from the sources)
  std::vector<std::string> columns_;  // one per input element, once widths are known
  std::vector<ScopePlot> plots_;
  std::vector<bool> plot_signals_given_;  // per plot: `signals` was written (else: all columns)
};

}  // namespace blockflow::blocks
