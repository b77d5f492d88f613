#include "sweep_command.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "blockflow/diagram_builder.h"
#include "blockflow/errors.h"
#include "blockflow/observer.h"
#include "blockflow/plugin_loader.h"
#include "blockflow/registry.h"
#include "blockflow/simulator.h"
#include "cli_checks.h"

namespace blockflow::cli {

namespace {

struct RunOutcome {
  bool completed = false;
  std::string error;
  std::map<std::string, double> metrics;
};

// "seed=1..5" or "gain=[0.5, 1, 2]"-free form "gain=0.5,1,2": the name and one JSON value each.
std::pair<std::string, std::vector<nlohmann::json>> parse_values(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size())
    throw DiagramError("cli.sweep", "--values", "expected NAME=V1,V2,... or NAME=A..B, got \"" + text + "\"");
  const std::string name = text.substr(0, eq), list = text.substr(eq + 1);
  std::vector<nlohmann::json> values;
  // A range is one A..B: values with ".." in a list ("../a,../b", a string "\"tan..gent\"") are
  // a list, which has a comma or a quote.
  const auto dots = list.find("..");
  const bool range = dots != std::string::npos && list.find_first_of(",\"[{") == std::string::npos;
  if (range) {
    // Whole numbers only ("1e3", "nan", "inf" and "2.5" are not), each within long long; the
    // count b - a + 1 is computed in unsigned arithmetic, which cannot overflow when a <= b.
    constexpr unsigned long long kMaxValues = 100000;
    long long a = 0, b = 0;
    std::size_t used_a = 0, used_b = 0;
    try {
      a = std::stoll(list.substr(0, dots), &used_a);
      b = std::stoll(list.substr(dots + 2), &used_b);
    } catch (const std::exception&) {  // not a number, or out of the range of long long
      used_a = 0;
    }
    if (used_a != dots || used_b != list.size() - dots - 2 || b < a)
      throw DiagramError("cli.sweep", "--values",
                         "expected A..B with whole numbers A <= B (at most " + std::to_string(kMaxValues) + " values), got \"" +
                             list + "\"");
    const unsigned long long span = static_cast<unsigned long long>(b) - static_cast<unsigned long long>(a);
    if (span >= kMaxValues)
      throw DiagramError("cli.sweep", "--values",
                         "\"" + list + "\" is " + (span == std::numeric_limits<unsigned long long>::max() ? std::string("2^64")
                                                                                                       : std::to_string(span + 1)) +
                             " values; a sweep runs at most " + std::to_string(kMaxValues));
    values.reserve(static_cast<std::size_t>(span) + 1);
    for (unsigned long long i = 0; i <= span; ++i)  // not `v <= b; ++v`, which overflows at b = LLONG_MAX
      values.emplace_back(static_cast<long long>(static_cast<unsigned long long>(a) + i));
  } else {
    // The commas between values, not those inside a JSON array, object or string ("[1,2],[3]").
    const auto next_comma = [&](std::size_t from) {
      int depth = 0;
      bool in_string = false;
      for (std::size_t i = from; i < list.size(); ++i) {
        const char c = list[i];
        if (in_string) {
          if (c == '\\') ++i;
          else if (c == '"') in_string = false;
        } else if (c == '"') {
          in_string = true;
        } else if (c == '[' || c == '{') {
          ++depth;
        } else if ((c == ']' || c == '}') && depth > 0) {
          --depth;
        } else if (c == ',' && depth == 0) {
          return i;
        }
      }
      return std::string::npos;
    };
    std::size_t start = 0;
    while (start <= list.size()) {
      const auto comma = next_comma(start);
      const std::string item = list.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (item.empty()) throw DiagramError("cli.sweep", "--values", "empty value in \"" + list + "\"");
      // "1..3,5": a range cannot be one of a list's values (it would be the text "1..3").
      if (item.front() != '"' && item.front() != '[' && item.front() != '{' && item.find("..") != std::string::npos)
        throw DiagramError("cli.sweep", "--values",
                           "\"" + item + "\" in the list \"" + list + "\": a range A..B is a whole --values, not one of a " +
                               "list's values; write the numbers out, or quote the text (\"\\\"" + item + "\\\"\")");
      // Read as --set reads a value (a bare word is a string), with its limits.
      values.push_back(Override::parse(name + "=" + item, "--values").value);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  return {name, values};
}

RunOutcome run_one(const SweepOptions& o, const std::string& name, const nlohmann::json& value) {
  RunOutcome r;
  try {
    LoadOptions lo;
    for (const auto& s : o.sets) lo.overrides.push_back(Override::parse(s));
    lo.overrides.push_back({name, value, "--values"});
    lo.t_end = o.t_end;
    lo.defer_errors = true;
    DiagramSpec spec = load_diagram_file(o.diagram, lo);
    Registry registry;
    register_builtin_blocks(registry);
    PluginLoader loader(registry);
    Diagnostics problems;
    for (const auto& p : o.plugins) loader.load({p, {}, "--plugin", 0}, problems);
    for (const auto& p : spec.plugins) loader.load(p, problems);
    problems.throw_if_any();
    auto diagram = build_diagram(spec, registry);
    Simulator sim(*diagram, spec.simulation);
    try {
      sim.run();
      r.completed = true;
    } catch (const RunError& e) {
      r.error = e.format();
    }
    // A block whose report_metrics() throws loses its own metrics, not the others' (as in run).
    std::optional<RunError> metrics_failure;
    for (const auto& [k, v] : sim.metrics(&metrics_failure)) r.metrics[k] = v;
    if (metrics_failure) {
      r.completed = false;
      if (r.error.empty()) r.error = metrics_failure->format();
    }
  } catch (const DiagramError& e) {
    // The value may be what is wrong (a period of 0 is refused, 0.01 was not): say which run —
    // for the diagram's own problems, not for the file's syntax, the command line or plugins.
    std::vector<Diagnostic> list = e.diagnostics();
    for (auto& d : list)
      if (!(d.id.rfind("file.", 0) == 0 || d.id.rfind("json.", 0) == 0 || d.id.rfind("cli.", 0) == 0 ||
            d.id.rfind("plugin.", 0) == 0 || d.id.rfind("registry.", 0) == 0))
        d.message += " (in the run with " + name + " = " + value.dump() + " of --values)";
    throw DiagramError(std::move(list));
  } catch (const RunError& e) {  // a block's report_metrics(); the run's own error comes first
    r.completed = false;
    if (r.error.empty()) r.error = e.format();
  } catch (const std::exception& e) {
    r.completed = false;
    if (r.error.empty()) r.error = printable_text(e.what());
  }
  return r;
}

std::string cell(double v) {
  if (std::isnan(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

void add_sweep_command(CLI::App& app, SweepOptions& o) {
  auto* sub = app.add_subcommand("sweep", "run a diagram once per value of a parameter; print the metrics, their mean and worst");
  sub->add_option("diagram", o.diagram, "diagram file (.json)")->required();
  sub->add_option("--values", o.values, "NAME=V1,V2,... or NAME=A..B: the parameter (as --set names it) and its values")
      ->required();
  sub->add_option("--set", o.sets, "override a parameter in every run (as for run)")->take_all();
  sub->add_option("--t-end", o.t_end, "override simulation.t_end (s)")->check(finite_seconds());
  sub->add_option("--plugin", o.plugins, "load a plugin library; repeatable")->take_all()->allow_extra_args(false);
  sub->add_option("-j,--jobs", o.jobs, "runs at a time")->check(CLI::Range(1, 256));
  sub->add_flag("--json", o.json, "print the table as JSON");
}

int run_sweep_command(const SweepOptions& o) {
  const auto [name, values] = parse_values(o.values);
  // --t-end would override the swept t_end in every run, and the rows would be labelled with
  // values none of them ran.
  if (o.t_end && name == "simulation.t_end")
    throw DiagramError("cli.sweep", "--t-end",
                       "--t-end and --values simulation.t_end both set t_end; give one of them");
  // The first run also validates the diagram: a bad file is reported once, exit 2.
  std::vector<RunOutcome> out(values.size());
  out[0] = run_one(o, name, values[0]);
  std::atomic<std::size_t> next{1};
  std::vector<std::exception_ptr> errors(values.size());
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < values.size();) {
      try {
        out[i] = run_one(o, name, values[i]);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  std::vector<std::thread> pool;
  const int n = std::min<int>(o.jobs, static_cast<int>(values.size()) - 1);
  for (int k = 1; k < n; ++k) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);

  std::set<std::string> keys;
  for (const auto& r : out)
    for (const auto& [k, v] : r.metrics) keys.insert(k);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto get = [&](const RunOutcome& r, const std::string& k) {
    auto it = r.metrics.find(k);
    return it == r.metrics.end() ? nan : it->second;
  };
  std::map<std::string, double> mean, worst;
  for (const auto& k : keys) {
    double s = 0, w = -std::numeric_limits<double>::infinity();
    int count = 0;
    bool any_nan = false;
    for (const auto& r : out) {
      const double v = get(r, k);
      if (std::isnan(v) || !r.completed) {
        any_nan = true;
        continue;
      }
      s += v;
      w = std::max(w, v);
      ++count;
    }
    mean[k] = count && !any_nan ? s / count : nan;
    worst[k] = count && !any_nan ? w : nan;
  }
  bool all_ok = true;
  for (const auto& r : out) all_ok = all_ok && r.completed;
  if (o.json) {
    nlohmann::json j;
    j["diagram"] = o.diagram;
    j["parameter"] = name;
    j["runs"] = nlohmann::json::array();
    for (std::size_t i = 0; i < values.size(); ++i) {
      nlohmann::json row{{"value", values[i]}, {"completed", out[i].completed}};
      nlohmann::json m = nlohmann::json::object();
      for (const auto& [k, v] : out[i].metrics) m[k] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
      row["metrics"] = m;
      if (!out[i].error.empty()) row["error"] = out[i].error;
      j["runs"].push_back(row);
    }
    for (const auto* agg : {&mean, &worst}) {
      nlohmann::json m = nlohmann::json::object();
      for (const auto& [k, v] : *agg) m[k] = std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
      j[agg == &mean ? "mean" : "worst"] = m;
    }
    // A diagram path or an error message need not be UTF-8 (a file name is bytes): the JSON
    // has U+FFFD for what is not.
    std::printf("%s\n", j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    return all_ok ? 0 : 3;
  }
  std::map<std::string, int> width;
  for (const auto& k : keys) width[k] = std::max<int>(12, static_cast<int>(k.size()));
  std::printf("%-12s", name.c_str());
  for (const auto& k : keys) std::printf(" %*s", width[k], k.c_str());
  std::printf("\n");
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::string v = values[i].is_string() ? values[i].get<std::string>() : values[i].dump();
    std::printf("%-12s", v.c_str());
    for (const auto& k : keys) std::printf(" %*s", width[k], cell(get(out[i], k)).c_str());
    if (!out[i].completed) std::printf("  failed: %s", out[i].error.c_str());
    std::printf("\n");
  }
  if (keys.empty()) {
    // A run that failed may have lost metrics its diagram does report: say so only of a clean sweep.
    std::printf(all_ok ? "(no metrics: no block of the diagram reports one; mse does)\n" : "(no metrics from these runs)\n");
    return all_ok ? 0 : 3;
  }
  for (const auto* agg : {&mean, &worst}) {
    std::printf("%-12s", agg == &mean ? "mean" : "worst (max)");
    for (const auto& k : keys) std::printf(" %*s", width[k], cell(agg->at(k)).c_str());
    std::printf("\n");
  }
  return all_ok ? 0 : 3;
}

}  // namespace blockflow::cli
