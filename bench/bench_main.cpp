// blockflow_bench: Google Benchmark's main, plus a summary computed from the medians of this
// very run: engine / baseline ratios for every "<name>/engine" with a "<name>/baseline" (and
// "<name>/engine_compiled", compiled mode, against the same baseline) (the
// targets are for open_loop and direct; the others explain those), the gain chain's cost per
// block and step, and the parse + build time, each against its target
// (docs/performance.md). Every Google Benchmark flag works as usual; tools/bench passes
// --benchmark_repetitions (>= 5), interleaving and aggregate-only display.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace {

struct Median {
  double real_s = 0.0, cpu_s = 0.0;
  long long repetitions = 0;
  std::map<std::string, double> counters;
};

// Shows what Google Benchmark's own reporter for --benchmark_format shows, and keeps the median
// of every benchmark.
class SummaryReporter : public benchmark::BenchmarkReporter {
 public:
  explicit SummaryReporter(std::unique_ptr<benchmark::BenchmarkReporter> shown) : shown_(std::move(shown)) {}
  bool ReportContext(const Context& context) override { return shown_->ReportContext(context); }
  void Finalize() override { shown_->Finalize(); }
  void ReportRuns(const std::vector<Run>& runs) override {
    shown_->ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Aggregate || r.aggregate_name != "median" || r.error_occurred) continue;
      Median m;
      const double to_s = 1.0 / benchmark::GetTimeUnitMultiplier(r.time_unit);
      m.real_s = r.GetAdjustedRealTime() * to_s;
      m.cpu_s = r.GetAdjustedCPUTime() * to_s;
      m.repetitions = r.repetitions;
      for (const auto& [name, c] : r.counters) m.counters[name] = c.value;
      medians[r.run_name.str()] = m;
    }
  }
  std::map<std::string, Median> medians;

 private:
  std::unique_ptr<benchmark::BenchmarkReporter> shown_;
};

std::string seconds(double s) {
  char buf[32];
  if (s >= 1.0) std::snprintf(buf, sizeof buf, "%.3f s", s);
  else if (s >= 1e-3) std::snprintf(buf, sizeof buf, "%.2f ms", s * 1e3);
  else if (s >= 1e-6) std::snprintf(buf, sizeof buf, "%.2f us", s * 1e6);
  else std::snprintf(buf, sizeof buf, "%.2f ns", s * 1e9);
  return buf;
}

const char* verdict(bool ok) { return ok ? "met" : "MISSED"; }

void print_summary(std::FILE* out, const std::map<std::string, Median>& m) {
  if (m.empty()) return;
  long long reps = 0;
  for (const auto& [name, x] : m) reps = std::max(reps, x.repetitions);
  std::fprintf(out, "\nSummary: medians of %lld repetitions, CPU time of the process (on a shared machine, wall time\n"
                   "also counts the time spent waiting for a core; it is in Google Benchmark's table above)\n\n", reps);
  std::fprintf(out, "| benchmark | engine | baseline | ratio | steps/s (engine) |\n|---|---|---|---|---|\n");
  std::vector<std::string> targets;
  for (const auto& [name, engine] : m) {
    const std::string suffix = "/engine";
    if (name.size() <= suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    const std::string base = name.substr(0, name.size() - suffix.size());
    auto b = m.find(base + "/baseline");
    if (b == m.end()) continue;
    const double ratio = engine.cpu_s / b->second.cpu_s;
    const double steps = engine.counters.count("steps") ? engine.counters.at("steps") : 0.0;
    std::fprintf(out, "| %s | %s | %s | %.3f | %.3g |\n", base.c_str(), seconds(engine.cpu_s).c_str(),
                seconds(b->second.cpu_s).c_str(), ratio, steps > 0 ? steps / engine.cpu_s : 0.0);
    if (base != "open_loop" && base != "direct") continue;  // the two cases; the rest explain them
    char line[200];
    std::snprintf(line, sizeof line, "%s engine / baseline = %.3f (target <= 1.3, aim 1.1): %s", base.c_str(), ratio,
                  verdict(ratio <= 1.3));
    targets.push_back(line);
    // The same diagram in compiled mode (docs/compiled.md), against the same baseline.
    if (auto c = m.find(base + "/engine_compiled"); c != m.end()) {
      const double r = c->second.cpu_s / b->second.cpu_s;
      std::fprintf(out, "| %s, compiled mode | %s | %s | %.3f | %.3g |\n", base.c_str(), seconds(c->second.cpu_s).c_str(),
                   seconds(b->second.cpu_s).c_str(), r, steps > 0 ? steps / c->second.cpu_s : 0.0);
      std::snprintf(line, sizeof line, "%s compiled mode / baseline = %.3f (target <= 1.3, aim 1.1): %s", base.c_str(), r,
                    verdict(r <= 1.3));
      targets.push_back(line);
    }
  }
  std::vector<std::pair<int, double>> per_block;  // N, seconds per block and step
  for (const auto& [name, x] : m) {
    if (name.rfind("gain_chain/", 0) != 0 || !x.counters.count("steps")) continue;
    const double steps = x.counters.at("steps"), n = x.counters.at("blocks");
    std::fprintf(out, "| gain chain, N = %.0f (per major step) | %s | | | %.3g |\n", n, seconds(x.cpu_s / steps).c_str(),
                steps / x.cpu_s);
    per_block.emplace_back(static_cast<int>(n), x.cpu_s / (steps * n));
  }
  for (const auto& [name, x] : m) {
    if (name.rfind("parse_build/", 0) != 0) continue;
    const double n = x.counters.count("blocks") ? x.counters.at("blocks") : 0.0;
    std::fprintf(out, "| parse + build, %.0f blocks | %s | | | |\n", n, seconds(x.cpu_s).c_str());
    char line[160];
    std::snprintf(line, sizeof line, "parse + build of %.0f blocks = %s (target < 0.5 s): %s", n,
                  seconds(x.cpu_s).c_str(), verdict(x.cpu_s < 0.5));
    targets.push_back(line);
  }
  if (!per_block.empty()) {
    std::sort(per_block.begin(), per_block.end());
    std::fprintf(out, "\nGain chain, cost per block and step:");
    double lo = 1e300, hi = 0.0;
    for (const auto& [n, s] : per_block) {
      std::fprintf(out, "  N=%d %s", n, seconds(s).c_str());
      if (n >= 100) lo = std::min(lo, s), hi = std::max(hi, s);
    }
    std::fprintf(out, "\n");
    if (hi > 0.0) {
      char line[160];
      std::snprintf(line, sizeof line, "gain chain per block-step, max / min over N = 100 ... 100 000 = %.2f (target <= 2): %s",
                    hi / lo, verdict(hi / lo <= 2.0));
      targets.push_back(line);
    }
  }
  std::fprintf(out, "\nTargets:\n");
  for (const auto& t : targets) std::fprintf(out, "  %s\n", t.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  // With --benchmark_format=json (or csv) stdout carries that format alone; the summary goes to
  // stderr.
  std::string format = "console";
  for (int i = 1; i < argc; ++i)
    if (std::string(argv[i]).rfind("--benchmark_format=", 0) == 0) format = std::string(argv[i]).substr(19);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::unique_ptr<benchmark::BenchmarkReporter> shown;
  if (format == "json") shown = std::make_unique<benchmark::JSONReporter>();
  else if (format == "console")
    shown = std::make_unique<benchmark::ConsoleReporter>(isatty(STDOUT_FILENO) ? benchmark::ConsoleReporter::OO_Color
                                                                                : benchmark::ConsoleReporter::OO_None);
  else {
    std::fprintf(stderr, "blockflow_bench: --benchmark_format=%s: expected console or json\n", format.c_str());
    return 2;
  }
  SummaryReporter reporter(std::move(shown));
  benchmark::RunSpecifiedBenchmarks(&reporter);
  print_summary(format == "console" ? stdout : stderr, reporter.medians);
  benchmark::Shutdown();
  return 0;
}
