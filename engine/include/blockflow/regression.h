#pragma once
// Regression testing of diagrams against golden traces (docs/regression-tests.md).
//
// A diagram may carry
//   "test":   { "golden": "expected/<file stem>", "atol": 1e-9, "rtol": 1e-9, "time_tol": 0,
//               "every": 1, "signals": { "<scope>.<column>": { "atol": ..., "rtol": ..., "time_tol": ... } } }
//   "expect": { "metrics.<block id>": { "min": ..., "max": ... } }
// Goldens are plain CSV files, one per scope, in the scope CSV format (header "t,<columns>",
// shortest round-trip numbers: exact and diff-friendly).
#include <filesystem>
#include <memory>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "blockflow/diagram_spec.h"
#include "blockflow/errors.h"
#include "blockflow/observer.h"

namespace blockflow {

struct Tolerance {
  double atol = 1e-9;
  double rtol = 1e-9;
  double time_tol = 0.0;  // s: a sample may match the expected value up to this far in time
};

struct TestConfig {
  std::filesystem::path golden_dir;  // absolute or relative to the current folder
  Tolerance tolerance;
  std::map<std::string, Tolerance> signals;  // "<scope>.<column>"
  long long every = 1;                       // keep every N-th row in goldens
  struct Expectation {
    std::string key;  // "metrics.mse_last70"
    std::optional<double> min, max;
  };
  std::vector<Expectation> expectations;
  const Tolerance& tolerance_for(const std::string& signal) const;
};

// Reads "test" and "expect" from the diagram's document; problems are DiagramError diagnostics
// with pointers (/test/atol). The default golden folder is <diagram folder>/expected/<file stem>.
TestConfig read_test_config(const DiagramSpec& spec);

// A golden or recorded trace: column names (without t) and rows.
struct Table {
  std::vector<std::string> columns;
  std::vector<double> t;
  std::vector<std::vector<double>> rows;
};
// Throws std::runtime_error naming the file, the line and the column: a header that is not
// "t,...", a row of another length, a cell that is not a finite number (a run never records
// NaN or infinity, so a golden that has one is damaged).
Table read_csv_table(const std::filesystem::path& path);
void write_csv_table(const std::filesystem::path& path, const Table& table);  // atomically
// The same written into a temporary file beside `path` and left there, complete: rename() puts
// it in place, and destroying it unrenamed removes it (observer.h). Throws std::runtime_error
// (with nothing left on disk) when the folder cannot be made or the file written.
std::unique_ptr<PendingFile> stage_csv_table(const std::filesystem::path& path, const Table& table);
Table table_from_trace(const MemoryRecorder::Trace& trace, long long every);

// One signal's comparison.
struct SignalReport {
  std::string signal;  // "<scope>.<column>"
  Tolerance tolerance;
  long long samples = 0, failures = 0;
  double first_t = 0, first_expected = 0, first_actual = 0;
  double worst_t = 0, worst_expected = 0, worst_actual = 0, worst_error = 0;
  bool ok() const { return failures == 0; }
};

struct ScopeReport {
  std::string scope;
  std::vector<std::string> problems;  // structural: missing golden, columns, row count, times
  std::vector<SignalReport> signals;
  // k >= 2 when one trace is the other with only every k-th row kept (the goldens recorded
  // with another "every" or scope period): the last problem says so, and only the rows at the
  // same times were compared. 0 otherwise.
  long long thinned = 0;
  bool ok() const;
};

ScopeReport compare_tables(const std::string& scope, const Table& expected, const Table& actual,
                           const TestConfig& config);

// Text for a person: which signal, first time out of tolerance, the largest error and where,
// the expected and actual values there.
std::string describe(const ScopeReport& report);
std::string describe(const SignalReport& report);

}  // namespace blockflow
