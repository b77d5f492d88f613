#include "sinks/scope.h"

#include <algorithm>
#include <utility>

#include "block_util.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

namespace {
constexpr long long kMaxColumns = 100'000;
}  // namespace

Scope::Scope(const BlockConfig& config) {
  const Params& params = config.params;
  const int n =
      params.has("inputs") ? params.integer("inputs") : std::max(1, config.highest_numbered_input());
  if (n > kMaxPortsPerBlock)  // before making a label per input
    throw BlockError("a connection names input u" + std::to_string(n) + "; a scope has at most " +
                         std::to_string(kMaxPortsPerBlock) + " inputs",
                     "block.too_many_ports");
  if (params.has("labels")) {
    labels_ = params.strings("labels");
    if (static_cast<int>(labels_.size()) != n) {
      throw ParamError("labels", "expected one label per input (" + std::to_string(n) + "), got " +
                                     std::to_string(labels_.size()));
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

  if (params.has("period")) {
    const double period = params.number("period");
    const double offset = params.number("offset");
    check_offset(period, offset);
    set_sample_time(SampleTime::discrete(period, offset));
  } else {
    set_sample_time(SampleTime::continuous());
  }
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
}

void Scope::output(const BlockContext& /*ctx*/) const {}

void register_scope(Registry& registry) {
  BlockTypeInfo info;
  info.type = "scope";
  info.category = "sinks";
  info.doc =
      "Records its inputs for the observers (memory, CSV files), one column per element, named by "
      "`labels` or by the signal's source (\"block.port\", \"block.port[i]\" for vectors). Without "
      "`period` it records at every major step, t = 0 and t_end included; with it, at t = offset + "
      "k period (s) below t_end. At most 100 000 columns.";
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
                     .doc("time of the first record, < period; used only with period"),
                 param("inputs", ParamType::Integer)
                     .optional()
                     .min(1)
                     .max(kMaxPortsPerBlock)
                     .doc("number of inputs; absent: the highest connected uN"),
                 param("labels", ParamType::Strings)
                     .optional()
                     .doc("one column name per input; absent: the source of each input")};
  info.factory = make_factory<Scope>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
