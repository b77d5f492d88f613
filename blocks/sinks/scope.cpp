#include "sinks/scope.h"

#include "blockflow/codegen.h"

#include <algorithm>
#include <set>
#include <string_view>
#include <utility>

#include "block_util.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

namespace {
constexpr long long kMaxColumns = 100'000;

constexpr const char* kPlotKeys = "file, title, from, to, signals, xlabel, ylabel";

std::string got(const nlohmann::json& v) { return describe_json(v); }

// A key as one token of a JSON pointer (RFC 6901).
std::string pointer_token(const std::string& key) {
  std::string out;
  for (char ch : key) {
    if (ch == '~') out += "~0";
    else if (ch == '/') out += "~1";
    else out += ch;
  }
  return out;
}

bool has_control_character(const std::string& s) {
  return std::any_of(s.begin(), s.end(), [](char ch) {
    const auto u = static_cast<unsigned char>(ch);
    return u < 0x20 || u == 0x7f;
  });
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Why `file` cannot name an image inside the output folder, or "" when it can.
std::string bad_plot_file(const std::string& file) {
  const std::string quoted = "'" + file + "'";
  if (file.empty()) return "expected a file name ending in .png or .svg, got an empty string";
  if (has_control_character(file)) return "expected a file name without control characters (newlines, tabs)";
  if (file.front() == '/') return "expected a path relative to the output folder, got the absolute path " + quoted;
  if (file.find('\\') != std::string::npos) return "expected '/' between folder names, got a backslash in " + quoted;
  std::size_t start = 0;
  while (true) {
    const std::size_t slash = file.find('/', start);
    const std::string part = file.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (part.empty()) return "expected no empty folder name ('//' or a trailing '/'), got " + quoted;
    if (part == "." || part == "..")
      return "expected a path inside the output folder, without '.' or '..', got " + quoted;
    // A folder in the output folder named like a file the run writes there would stand in
    // its way, this run and every later one.
    if (start == 0 && slash != std::string::npos &&
        (part == "summary.json" || ends_with(part, ".csv") || ends_with(part, ".tmp") || ends_with(part, ".gp")))
      return "expected a folder name that is not the name of an output file (summary.json, *.csv, *.tmp, *.gp), got " +
             quoted;
    if (slash == std::string::npos) {
      if (!(ends_with(part, ".png") || ends_with(part, ".svg")) || part.size() == 4)
        return "expected a file name ending in .png or .svg (lower case), got " + quoted;
      return "";
    }
    start = slash + 1;
  }
}

std::string text_of(const nlohmann::json& v, const std::string& param, const std::string& what) {
  if (!v.is_string()) throw ParamError(param, "expected " + what + " (a string), got " + got(v), "param.type");
  std::string s = v.get<std::string>();
  if (has_control_character(s))
    throw ParamError(param, "expected " + what + " without control characters (newlines, tabs), got " + got(v));
  return s;
}

double seconds_of(const nlohmann::json& v, const std::string& param) {
  if (!v.is_number()) throw ParamError(param, "expected a time in seconds (a number), got " + got(v), "param.type");
  return v.get<double>();
}

// Checks the `plots` parameter (everything but the signal names, which need the columns).
std::vector<ScopePlot> parse_plots(const nlohmann::json& value, const std::string& scope_id,
                                   std::vector<bool>& signals_given) {
  if (!value.is_array())
    throw ParamError("plots", "expected an array of plot objects ([{\"file\": \"name.png\"}]), got " + got(value),
                     "param.type");
  if (value.size() > static_cast<std::size_t>(kMaxPlotsPerScope))
    throw ParamError("plots", "expected at most " + std::to_string(kMaxPlotsPerScope) + " plots, got " +
                                  std::to_string(value.size()));
  std::vector<ScopePlot> plots;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string at = "plots/" + std::to_string(i);
    const nlohmann::json& entry = value[i];
    if (!entry.is_object())
      throw ParamError(at, "expected a plot object ({\"file\": \"name.png\" or \"name.svg\", ...}), got " + got(entry),
                       "param.type");
    for (const auto& [key, v] : entry.items()) {
      static const std::set<std::string> keys = {"file", "title", "from", "to", "signals", "xlabel", "ylabel"};
      if (!keys.count(key))
        throw ParamError(at + "/" + pointer_token(key),
                         "a plot has no key '" + key + "'; its keys are " + kPlotKeys, "param.unknown");
    }
    ScopePlot plot;
    plot.title = scope_id;
    if (!entry.contains("file"))
      throw ParamError(at + "/file", "a plot needs 'file': an image file name ending in .png or .svg", "param.missing");
    plot.file = text_of(entry["file"], at + "/file", "an image file name");
    if (std::string why = bad_plot_file(plot.file); !why.empty()) throw ParamError(at + "/file", why);
    for (std::size_t k = 0; k < plots.size(); ++k) {
      const std::string earlier = "plot " + std::to_string(k) + " ('" + plots[k].file + "')";
      if (plots[k].file == plot.file)
        throw ParamError(at + "/file", "expected a file no other plot of this scope writes, got '" + plot.file +
                                           "', also written by " + earlier);
      if (plots[k].script() == plot.script())
        throw ParamError(at + "/file", "'" + plot.file + "' would share its gnuplot script '" + plot.script() + "' with " +
                                           earlier + "; give one of them another name");
    }
    if (entry.contains("title")) plot.title = text_of(entry["title"], at + "/title", "a title");
    if (entry.contains("xlabel")) plot.xlabel = text_of(entry["xlabel"], at + "/xlabel", "an axis label");
    if (entry.contains("ylabel")) plot.ylabel = text_of(entry["ylabel"], at + "/ylabel", "an axis label");
    if (entry.contains("from")) plot.from = seconds_of(entry["from"], at + "/from");
    if (entry.contains("to")) plot.to = seconds_of(entry["to"], at + "/to");
    if (plot.from && plot.to && !(*plot.from < *plot.to))
      throw ParamError(at + "/to", "expected to > from (" + num(*plot.from) + " s), got " + num(*plot.to) + " s");
    const bool given = entry.contains("signals");
    if (given) {
      const nlohmann::json& list = entry["signals"];
      if (!list.is_array())
        throw ParamError(at + "/signals", "expected an array of column names of this scope, got " + got(list),
                         "param.type");
      if (list.empty()) throw ParamError(at + "/signals", "expected at least one column name, got an empty array");
      for (std::size_t k = 0; k < list.size(); ++k) {
        const std::string name = text_of(list[k], at + "/signals/" + std::to_string(k), "a column name");
        if (std::find(plot.signals.begin(), plot.signals.end(), name) != plot.signals.end())
          throw ParamError(at + "/signals/" + std::to_string(k), "expected each column once, got '" + name + "' twice");
        plot.signals.push_back(name);
      }
    }
    signals_given.push_back(given);
    plots.push_back(std::move(plot));
  }
  return plots;
}
}  // namespace

bool ScopePlot::svg() const { return ends_with(file, ".svg"); }

std::string ScopePlot::script() const { return file.substr(0, file.size() - 4) + ".gp"; }

Scope::Scope(const BlockConfig& config) {
  const Params& params = config.params;
  const int n =
      params.has("inputs") ? params.integer("inputs") : std::max(1, config.highest_numbered_input());
  if (n > kMaxPortsPerBlock)  // before making a label per input
    throw BlockError("a connection names input u" + std::to_string(n) + "; a scope has at most " +
                         std::to_string(kMaxPortsPerBlock) + " inputs",
                     "block.too_many_ports");
  // A connection to an input no scope has ("u0", "U1", "x") counts no input: the labels then
  // seem one too many, but the connection is the mistake, and the builder reports it there.
  const auto numbered = [](const std::string& port) { return port.empty() || input_number(port) > 0; };
  const bool misnamed_input =
      !std::all_of(config.connected_inputs.begin(), config.connected_inputs.end(), numbered);
  if (params.has("labels") && !(misnamed_input && static_cast<int>(params.strings("labels").size()) != n)) {
    labels_ = params.strings("labels");
    labels_given_ = true;
    if (static_cast<int>(labels_.size()) != n) {
      throw ParamError("labels", "expected one label per input (" + std::to_string(n) + "), got " +
                                     std::to_string(labels_.size()));
    }
    // Each label is a CSV column name: no separator, quote or control character, none twice.
    for (std::size_t i = 0; i < labels_.size(); ++i) {
      const std::string& l = labels_[i];
      if (l.empty())
        throw ParamError("labels", "expected a non-empty column name, got label " + std::to_string(i + 1) + " \"\"");
      if (has_control_character(l) || l.find_first_of(",\"") != std::string::npos)
        throw ParamError("labels", "expected column names without ',', '\"' or control characters, got label " +
                                       std::to_string(i + 1) + " " + nlohmann::json(l).dump());
      for (std::size_t j = 0; j < i; ++j)
        if (labels_[j] == l)
          throw ParamError("labels", "expected distinct column names, got " + nlohmann::json(l).dump() + " twice");
    }
  } else {
    for (int i = 1; i <= n; ++i) {
      const std::string port = "u" + std::to_string(i);
      auto source = config.input_sources.find(port);
      // "to": "log" (no port) reaches the only input of a one-input scope.
      if (source == config.input_sources.end() && n == 1) source = config.input_sources.find("");
      labels_.push_back(source != config.input_sources.end() ? source->second : port);
    }
  }
  for (int i = 1; i <= n; ++i) add_input("u" + std::to_string(i));
  if (params.has("plots")) plots_ = parse_plots(params.json("plots"), config.id, plot_signals_given_);

  if (!params.has("period") && params.number("offset") != 0.0)  // it would be ignored: a typo must not pass
    throw ParamError("offset", "an offset needs a period (the time of the first of the records made every "
                               "period); without period the scope records every major step");
  set_sample_time(params.has("period") ? discrete_sample_time(params) : SampleTime::continuous());
}

void Scope::resolve_widths(std::span<const int> input_widths) {
  if (std::find(input_widths.begin(), input_widths.end(), kInheritWidth) != input_widths.end()) return;
  long long total = 0;
  for (int w : input_widths) total += w;
  if (total > kMaxColumns)  // before making a name per column
    throw BlockError("a scope records at most " + std::to_string(kMaxColumns) + " values per row, its inputs carry " +
                     std::to_string(total));
  columns_.clear();
  for (std::size_t i = 0; i < input_widths.size(); ++i) {
    const int w = input_widths[i];
    if (w == 1) {
      columns_.push_back(labels_[i]);
    } else {
      for (int e = 0; e < w; ++e) columns_.push_back(labels_[i] + "[" + std::to_string(e) + "]");
    }
  }
  {  // a CSV header names each column once: not "t", the time's, and no name twice (a signal
     // recorded twice, or a label "a[0]" next to a vector labelled "a")
    std::vector<std::string_view> sorted(columns_.begin(), columns_.end());
    sorted.push_back("t");
    std::sort(sorted.begin(), sorted.end());
    const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
    if (twice != sorted.end()) {
      const std::string why = *twice == "t"
                                  ? std::string("a column would be named 't', the name of the time column; give another label")
                                  : "two columns would be named '" + std::string(*twice) + "'; give `labels` that tell them apart";
      if (labels_given_) throw ParamError("labels", why);  // the message points at the labels
      throw BlockError(why);
    }
  }
  for (std::size_t p = 0; p < plots_.size(); ++p) {
    ScopePlot& plot = plots_[p];
    if (!plot_signals_given_[p]) {
      plot.signals = columns_;
      continue;
    }
    for (std::size_t k = 0; k < plot.signals.size(); ++k) {
      if (std::find(columns_.begin(), columns_.end(), plot.signals[k]) != columns_.end()) continue;
      std::string known;
      for (const auto& c : columns_) {
        if (known.size() > 200) {
          known += ", ...";
          break;
        }
        known += (known.empty() ? "" : ", ") + c;
      }
      throw ParamError("plots/" + std::to_string(p) + "/signals/" + std::to_string(k),
                       "expected a column of this scope (" + known + "), got '" + plot.signals[k] + "'");
    }
  }
}

void Scope::output(const BlockContext& /*ctx*/) const {}

bool Scope::emit_code(CodePhase phase, CodeWriter&) const { return phase == CodePhase::Output; }  // nothing to compute

void register_scope(Registry& registry) {
  BlockTypeInfo info;
  info.type = "scope";
  info.category = "sinks";
  info.doc =
      "Records its inputs for the observers (memory, CSV files), one column per element, named by "
      "`labels` or by the signal's source (\"block.port\", \"block.port[i]\" for vectors). Without "
      "`period` it records at every major step, t = 0 and t_end included; with it, at t = offset + "
      "k period (s) below t_end. A scope without `period` is a continuous block: in a diagram of discrete "
      "blocks only it makes the run take steps of max_step (default t_end/1000) and record at each; give it the "
      "blocks' period to record at their hits (a Simulink scope inherits its input's rate). At most 100 000 columns. Each entry of `plots` is an image of the "
      "recorded signals: `blockflow run` writes a gnuplot script for it beside the CSV and, when gnuplot is "
      "installed, renders the PNG or SVG.";
  info.inputs = {{"u1 ... un", "any", "signals to record"}};
  info.outputs = {};
  info.params = {param("period", ParamType::Number)
                     .optional()
                     .positive()
                     .unit("s")
                     .doc("recording period; absent: every major step"),
                 param("offset", ParamType::Number)
                     .def(0)
                     .nonnegative()
                     .unit("s")
                     .doc("time of the first record, < period; only with period (an offset > 0 without one is an error)"),
                 param("inputs", ParamType::Integer)
                     .optional()
                     .min(1)
                     .max(kMaxPortsPerBlock)
                     .doc("number of inputs; absent: the highest connected uN"),
                 param("labels", ParamType::Strings)
                     .optional()
                     .doc("one column name per input; absent: the source of each input"),
                 param("plots", ParamType::Any)
                     .optional()
                     .doc("images that `blockflow run` renders with gnuplot beside the CSV: an array of "
                          "{\"file\": \"name.png\" or \"name.svg\", \"title\", \"from\", \"to\" (s), "
                          "\"signals\" (column names), \"xlabel\", \"ylabel\"} (docs/diagram-format.md, Plots)")};
  info.factory = make_factory<Scope>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
