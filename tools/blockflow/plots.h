#pragma once
// `blockflow run`'s plots: for every entry of a scope's `plots` parameter, a gnuplot script
// beside the scope's CSV in the output folder, then the image it draws when gnuplot is on PATH
// (docs/diagram-format.md#plots). Blocks do no I/O; this is the CLI's part.
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "blockflow/diagram.h"
#include "blockflow/diagram_spec.h"
#include "blockflow/errors.h"
#include "sinks/scope.h"

namespace blockflow::cli {

struct PlotJob {
  std::string scope;                  // the scope's block id
  int index = 0;                      // in its `plots`
  const blocks::ScopePlot* plot = nullptr;
  std::string csv;                    // the scope's CSV, relative to the output folder
  std::vector<int> columns;           // gnuplot column numbers (1 is t) of plot->signals
  std::string empty;                  // why the plot has no rows ("its window starts at ..."), or ""
};

// The plots of every scope of the diagram, in block order. Two scopes that would write the same
// image or script are reported in `problems` (param.value, at the second one's file).
std::vector<PlotJob> collect_plots(const Diagram& diagram, const DiagramSpec& spec, Diagnostics& problems);

// The gnuplot script of one plot. Run in the output folder; all its paths are relative to it.
// `gnuplot SCRIPT` draws the image; `gnuplot -c SCRIPT FILE` draws it into FILE instead.
std::string gnuplot_script(const PlotJob& job, const std::string& diagram_name);

// A string as a gnuplot single-quoted string: no backquote substitution, '' for a quote.
std::string gnuplot_quote(const std::string& s);

struct PlotRun {
  bool enabled = true;    // false: --no-plots
  bool completed = true;  // the simulation reached t_end (else the scripts are written, not run)
};

// After the CSVs are committed: writes every script, renders every image (to a temporary name,
// renamed into place), removes an earlier image that this run does not replace, warns on stderr.
// `stop` is set by SIGINT/SIGTERM while it runs. Returns summary.json's "plots" list.
nlohmann::json make_plots(const std::vector<PlotJob>& jobs, const std::filesystem::path& out,
                          const std::string& diagram_name, const PlotRun& run, volatile std::sig_atomic_t* stop);

}  // namespace blockflow::cli
