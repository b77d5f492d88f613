#include "test_command.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>

#include <signal.h>

#include <nlohmann/json.hpp>

#include "blockflow/diagram_builder.h"
#include "blockflow/errors.h"
#include "blockflow/observer.h"
#include "blockflow/plugin_loader.h"
#include "blockflow/regression.h"
#include "blockflow/registry.h"
#include "blockflow/simulator.h"

namespace blockflow::cli {

namespace fs = std::filesystem;

namespace {

struct Outcome {
  bool ok = false;
  bool changed = false;  // --update: a golden was created, rewritten or removed
  std::string text;      // what to print for this diagram
};

// The diagram's `expect` bounds on its metrics; each one missed adds a line to `body`.
bool check_expectations(const TestConfig& config, const std::vector<std::pair<std::string, double>>& metrics,
                        std::string& body) {
  bool ok = true;
  for (const auto& x : config.expectations) {
    const std::string id = x.key.substr(std::string("metrics.").size());
    auto it = std::find_if(metrics.begin(), metrics.end(), [&](const auto& m) { return m.first == id; });
    if (it == metrics.end()) {
      body += "  expect " + x.key + ": the diagram reports no such metric\n";
      ok = false;
      continue;
    }
    const double v = it->second;
    const bool pass = std::isfinite(v) && (!x.min || v >= *x.min) && (!x.max || v <= *x.max);
    if (!pass) {
      ok = false;
      body += "  expect " + x.key + " = " + (std::isfinite(v) ? format_double(v) : std::string("null")) + ", outside [" +
              (x.min ? format_double(*x.min) : "-inf") + ", " + (x.max ? format_double(*x.max) : "inf") + "]\n";
    }
  }
  return ok;
}

// What a JSON file found in a folder is. Every diagram has the top-level key "blockflow" (the
// format version; the loader refuses a file without it, diagram.version), and other JSON files
// (package.json, an editor's settings, a network's initial_weights beside its diagram) have not.
// A file that is not valid JSON up to that key cannot be told apart from a broken diagram, so
// it is taken for one, and fails.
enum class JsonKind { diagram, other };

JsonKind json_kind(const fs::path& file) {
  struct TopLevelKey : nlohmann::json_sax<nlohmann::json> {
    int depth = 0;
    bool found = false, broken = false;
    bool null() override { return true; }
    bool boolean(bool) override { return true; }
    bool number_integer(number_integer_t) override { return true; }
    bool number_unsigned(number_unsigned_t) override { return true; }
    bool number_float(number_float_t, const string_t&) override { return true; }
    bool string(string_t&) override { return true; }
    bool binary(binary_t&) override { return true; }
    bool start_object(std::size_t) override {
      ++depth;
      return true;
    }
    // A diagram's own keys: "blockflow", "blocks", "connections", or a misspelling of the first
    // two ("Blockflow", "blockflw"): any top-level key that starts with "block" in any case. A
    // diagram whose version key is misspelt is then tested, and fails with the loader's
    // message, rather than being skipped.
    bool key(string_t& k) override {
      std::string head = k.substr(0, 5);
      for (char& c : head) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      found = depth == 1 && (head == "block" || k == "connections");
      return !found;  // found: stop reading
    }
    bool end_object() override {
      --depth;
      return true;
    }
    bool start_array(std::size_t) override { return depth++ > 0; }  // an array at the top: not a diagram
    bool end_array() override {
      --depth;
      return true;
    }
    bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override {
      broken = true;
      return false;
    }
  } sax;
  std::ifstream in(file, std::ios::binary);
  if (!in) return JsonKind::diagram;  // unreadable: the loader says why
  nlohmann::json::sax_parse(in, &sax, nlohmann::json::input_format_t::json, true, true);
  return sax.found || sax.broken ? JsonKind::diagram : JsonKind::other;
}

// Diagram files under the given paths: files as given, folders searched recursively for
// *.json, skipping hidden files and folders (.vscode, .git), golden folders named "expected",
// run output folders (with a summary.json), and JSON files that are not diagrams (`skipped`).
std::vector<fs::path> collect(const std::vector<std::string>& paths, std::vector<fs::path>& skipped, std::string& error) {
  std::vector<fs::path> out;
  for (const auto& p : paths) {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) {
      out.emplace_back(p);
    } else if (fs::is_directory(p, ec)) {
      std::vector<fs::path> found, others;
      // A subfolder this user may not read holds no diagram it could test: skipped.
      for (auto it = fs::recursive_directory_iterator(p, fs::directory_options::skip_permission_denied, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        // Hidden entries are an editor's or a tool's; golden folders, and the output folders of
        // runs (a summary.json in them), hold no diagrams.
        // The forms with an error code: an entry whose status cannot be read (a symbolic link
        // that loops, a file deleted meanwhile) is not a diagram, not a reason to stop.
        std::error_code probe;
        const std::string name = it->path().filename().string();
        if (it->is_directory(probe) &&
            (name.front() == '.' || name == "expected" || fs::exists(it->path() / "summary.json", probe))) {
          it.disable_recursion_pending();
          continue;
        }
        if (name.front() == '.' || !it->is_regular_file(probe) || it->path().extension() != ".json") continue;
        (json_kind(it->path()) == JsonKind::diagram ? found : others).push_back(it->path());
      }
      if (ec) {  // the walk itself stopped: the diagrams after that point would go untested
        error = "error[file.read] " + p + ": cannot read the folder: " + ec.message();
        return {};
      }
      std::sort(found.begin(), found.end());
      std::sort(others.begin(), others.end());
      out.insert(out.end(), found.begin(), found.end());
      skipped.insert(skipped.end(), others.begin(), others.end());
    } else {
      error = fs::exists(p, ec) ? "error[file.read] " + p + ": not a regular file or a folder"
                                : "error[file.not_found] " + p + ": no such file or folder";
      return {};
    }
  }
  return out;
}

// Temporary files "<golden>.<pid>.tmp" (or "<pid>-<n>") of a `test --update` that was killed
// while it wrote them, whose process this one cannot see (kill(pid, 0) fails with ESRCH). They
// are named, not removed: a process in another PID namespace (a container) or on another host
// sharing the folder looks dead from here and may still be writing its file.
std::vector<fs::path> stale_temps(const fs::path& golden) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(golden.parent_path(), ec)) {
    const long pid = PendingFile::temp_owner(e.path().filename().string(), golden.filename().string());
    std::error_code rm;
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH && e.is_regular_file(rm) && !e.is_symlink(rm))
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The CSV files in a goldens' folder other than `names`, sorted.
std::vector<fs::path> other_csv_files(const fs::path& folder, const std::vector<std::string>& names) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (fs::is_directory(folder, ec))
    for (const auto& e : fs::directory_iterator(folder, ec))
      if (e.path().extension() == ".csv" && std::find(names.begin(), names.end(), e.path().filename().string()) == names.end())
        out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

// A per-signal tolerance must name a recorded column: a typo must not be silently ignored.
bool check_signal_keys(const TestConfig& config, const MemoryRecorder& rec, std::string& body) {
  bool ok = true;
  for (const auto& [sig, tol] : config.signals) {
    bool found = false;
    for (const auto& trace : rec.traces())
      for (const auto& column : trace.columns) found = found || trace.id + "." + column == sig;
    if (!found) {
      body += "  test.signals: \"" + sig + "\" names no recorded column (expected <scope id>.<column>)\n";
      ok = false;
    }
  }
  return ok;
}

Outcome test_one(const fs::path& file, bool update) {
  Outcome o;
  const std::string label = file.string();
  try {
    LoadOptions lo;
    lo.defer_errors = true;
    DiagramSpec spec = load_diagram_file(file, lo);
    // Each diagram gets its own registry: the plugins it lists are its own.
    Registry registry;
    register_builtin_blocks(registry);
    PluginLoader loader(registry);
    Diagnostics plugin_problems;
    for (const auto& p : spec.plugins) loader.load(p, plugin_problems);
    plugin_problems.throw_if_any();
    auto diagram = build_diagram(spec, registry);
    TestConfig config = read_test_config(spec);
    Simulator sim(*diagram, spec.simulation);
    MemoryRecorder rec;
    sim.add_observer(&rec);
    sim.run();

    std::string body;
    bool ok = true;
    long long signals = 0, samples = 0;
    if (update) {
      // The goldens bless this run's traces; the `expect` bounds are requirements written by
      // hand, so a run that misses one is not blessed: nothing is written, the diagram fails.
      if (!check_expectations(config, sim.metrics(), body)) {
        o.text = "FAIL " + label + " (not updated: an expectation is not met)\n" + body;
        return o;
      }
      // Nor a diagram whose test settings name a column that is not there (a typo).
      if (!check_signal_keys(config, rec, body)) {
        o.text = "FAIL " + label + " (not updated: the test settings are wrong)\n" + body;
        return o;
      }
      // Every golden is written to a temporary file first, and only when all are complete are
      // they renamed in: a golden that cannot be written replaces none of the others.
      std::vector<std::string> kept;
      std::vector<std::unique_ptr<PendingFile>> staged;
      for (const auto& trace : rec.traces())
        for (const auto& f : stale_temps(config.golden_dir / (trace.id + ".csv")))
          body += "  note: " + f.string() + " is the temporary file of an update that did not finish (no process " +
                  "of its number is running here); delete it if no update elsewhere is writing this folder\n";
      for (const auto& trace : rec.traces()) {
        const fs::path golden = config.golden_dir / (trace.id + ".csv");
        Table actual = table_from_trace(trace, config.every);
        std::string what = "created", changes;  // the lines under this golden's own
        std::error_code ec;
        if (fs::exists(golden, ec)) {
          try {
            TestConfig exact = config;
            exact.tolerance = Tolerance{0, 0, 0};
            exact.signals.clear();
            ScopeReport r = compare_tables(trace.id, read_csv_table(golden), actual, exact);
            if (r.ok()) {
              what = "unchanged";
            } else {
              what = "updated";
              for (const auto& p : r.problems) changes += "    " + p + "\n";
              for (const auto& s : r.signals)
                if (!s.ok()) {
                  char largest[32];  // 3 digits: 7.35e-4 or 4.2e-11, where %f would print 0.000000
                  std::snprintf(largest, sizeof largest, "%.3g", s.worst_error);
                  changes += "    " + s.signal + ": " + std::to_string(s.failures) + " of " + std::to_string(s.samples) +
                             " samples changed, largest change " + largest + " at t = " + format_double(s.worst_t) + "\n";
                }
            }
          } catch (const std::exception&) {
            what = "rewritten (the old file could not be read)";
          }
        }
        if (what != "unchanged") {
          try {
            staged.push_back(stage_csv_table(golden, actual));
          } catch (const std::exception& e) {  // the staged ones are removed with `staged`
            o.text = "FAIL " + label + " (not updated: a golden cannot be written; no golden was replaced)\n  " +
                     printable_text(e.what()) + "\n";
            return o;
          }
        }
        o.changed = o.changed || what != "unchanged";
        kept.push_back(golden.filename().string());
        body += "  " + what + " " + golden.string() + " (" + std::to_string(actual.t.size()) + " rows)\n" + changes;
      }
      for (std::size_t i = 0; i < staged.size(); ++i) {
        try {
          staged[i]->rename();
        } catch (const std::exception& e) {  // a file that cannot be replaced though it could be written
          o.text = "FAIL " + label + " (" + std::to_string(i) + " of " + std::to_string(staged.size()) +
                   " changed goldens replaced before this one could not be)\n  " + printable_text(e.what()) + "\n";
          return o;
        }
      }
      // Other CSV files in the folder are named, never removed: the folder may be shared, or
      // hold the user's own files ("golden": "."), and a comparison never reads them.
      for (const auto& f : other_csv_files(config.golden_dir, kept))
        body += "  left " + f.string() + " in place (no scope of this diagram writes it; delete it if it is an old golden)\n";
      o.ok = true;
      o.text = (o.changed ? "UPDATED " : "UNCHANGED ") + label + "\n" + body;
      return o;
    }
    std::vector<std::string> compared;
    for (const auto& trace : rec.traces()) {
      const fs::path golden = config.golden_dir / (trace.id + ".csv");
      compared.push_back(golden.filename().string());
      std::error_code ec;
      if (!fs::exists(golden, ec)) {
        body += "  " + trace.id + ": no golden trace " + golden.string() + "; create it with `blockflow test --update " + label + "`\n";
        ok = false;
        continue;
      }
      Table expected;
      try {
        expected = read_csv_table(golden);
      } catch (const std::exception& e) {
        body += "  " + trace.id + ": " + e.what() + "\n";
        ok = false;
        continue;
      }
      ScopeReport r = compare_tables(trace.id, expected, table_from_trace(trace, config.every), config);
      // Goldens of the same trace kept at other rows: one line that says so, with the way out.
      if (r.thinned)
        r.problems.back() += "; if that is intended, record them again with `blockflow test --update " + label + "`";
      signals += static_cast<long long>(r.signals.size());
      for (const auto& s : r.signals) samples += s.samples;
      if (!r.ok()) {
        ok = false;
        body += describe(r);
      }
    }
    if (!check_signal_keys(config, rec, body)) ok = false;
    if (!check_expectations(config, sim.metrics(), body)) ok = false;
    // A golden no scope writes any more (a scope removed or renamed) is not compared: said, so
    // that the trace it held is not dropped from the test unnoticed; not a failure, since the
    // folder may hold other files.
    for (const auto& f : other_csv_files(config.golden_dir, compared))
      body += "  note: " + f.string() + " is no scope's golden in this run (a scope removed or renamed?); it is not compared\n";
    o.ok = ok;
    o.text = (ok ? "PASS " : "FAIL ") + label + " (" + std::to_string(rec.traces().size()) + " scopes, " +
             std::to_string(signals) + " signals, " + std::to_string(samples) + " samples" +
             (config.expectations.empty() ? "" : ", " + std::to_string(config.expectations.size()) + " expectations") + ")\n" + body;
  } catch (const DiagramError& e) {
    o.text = "FAIL " + label + " (invalid diagram)\n";
    for (const auto& d : e.diagnostics()) o.text += "  " + d.format() + "\n";
  } catch (const RunError& e) {
    o.text = "FAIL " + label + " (the run failed)\n  " + e.format() + "\n";
  } catch (const std::exception& e) {
    o.text = "FAIL " + label + "\n  " + e.what() + "\n";
  }
  return o;
}

}  // namespace

void add_test_command(CLI::App& app, TestOptions& options) {
  auto* test = app.add_subcommand("test", "run diagrams and compare every scope with its golden trace");
  test->add_option("paths", options.paths, "diagram files or folders (searched for *.json; default: diagrams)");
  test->add_flag("--update", options.update, "rewrite the golden traces from this run, and say what changed");
  test->add_option("-j,--jobs", options.jobs, "diagrams run at the same time")->check(CLI::Range(1, 256));
  test->add_flag("-q,--quiet", options.quiet, "print only failures and the summary");
}

int run_test_command(const TestOptions& options) {
  std::string error;
  auto paths = options.paths.empty() ? std::vector<std::string>{"diagrams"} : options.paths;
  std::vector<fs::path> skipped;
  auto files = collect(paths, skipped, error);
  if (!error.empty()) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 2;
  }
  const std::string skipped_text =
      skipped.empty() ? ""
                      : std::to_string(skipped.size()) + " JSON file" + (skipped.size() == 1 ? "" : "s") +
                            " skipped: not a diagram (no top-level \"blockflow\", \"blocks\" or \"connections\" key)";
  if (files.empty()) {
    std::fprintf(stderr, "error[test.none] no diagram files (*.json) under %s%s\n", paths[0].c_str(),
                 skipped.empty() ? "" : ("; " + skipped_text).c_str());
    return 2;
  }
  if (!options.quiet)
    for (const auto& f : skipped) std::printf("SKIP %s (not a diagram: no top-level \"blockflow\", \"blocks\" or \"connections\" key)\n", f.string().c_str());
  std::vector<Outcome> outcomes(files.size());
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < files.size();) outcomes[i] = test_one(files[i], options.update);
  };
  std::vector<std::thread> pool;
  const int n = std::min<int>(options.jobs, static_cast<int>(files.size()));
  for (int k = 1; k < n; ++k) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  std::size_t failed = 0, changed = 0;  // a failed diagram counts as failed, whatever it changed
  for (const auto& o : outcomes) {
    if (!o.ok) ++failed;
    else if (o.changed) ++changed;
    if (!o.ok || !options.quiet) std::fputs(o.text.c_str(), stdout);
  }
  const std::string skips = skipped.empty() ? "" : "; " + skipped_text;
  if (options.update)
    std::printf("blockflow test: %zu diagram%s, %zu updated, %zu unchanged, %zu failed%s\n", files.size(),
                files.size() == 1 ? "" : "s", changed, files.size() - failed - changed, failed, skips.c_str());
  else
    std::printf("blockflow test: %zu diagram%s, %zu passed, %zu failed%s\n", files.size(), files.size() == 1 ? "" : "s",
                files.size() - failed, failed, skips.c_str());
  return failed ? 1 : 0;
}

}  // namespace blockflow::cli
