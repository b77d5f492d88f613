#pragma once
// Small helpers for tests: build and run a diagram given as JSON text, observe in memory.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "blockflow/diagram.h"
#include "blockflow/errors.h"
#include "blockflow/observer.h"
#include "blockflow/registry.h"
#include "blockflow/simulator.h"

namespace blockflow::testing {

// The registry with every built-in block.
const Registry& builtin_registry();

struct RunResult {
  std::unique_ptr<Diagram> diagram;
  MemoryRecorder recorder;
  long long steps = 0;
  Context final_context;
};

// Parses, builds and runs the diagram (JSON text in the file format) to its t_end.
RunResult run_json(const std::string& json_text);
// Parses and builds only; throws DiagramError.
std::unique_ptr<Diagram> build_json(const std::string& json_text);
// The diagnostics of a diagram that must be rejected (fails the test if it builds).
std::vector<Diagnostic> rejection(const std::string& json_text);
// Runs the blockflow CLI with the arguments; returns exit code, captures stdout+stderr.
int run_cli(const std::string& args, std::string* output = nullptr);
// Runs a shell command line (sh -c); returns its exit code (-1 when it did not exit), stdout
// + stderr in *output.
int run_shell(const std::string& command, std::string* output = nullptr);

// The decimal n * 10^-digits as the C library reads it (correctly rounded): decimal(3, 1) is the
// double 0.3 a diagram means by "0.3", independently of any multiplication.
double decimal(long long n, int digits);

// A fixture with a fresh folder per test, <tmp>/blockflow_<suite>_<test>, removed afterwards.
class TempFolderTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  // Writes dir_/name (making its folders); returns its path.
  std::string write(const std::string& name, const std::string& text);
  static std::string slurp(const std::filesystem::path& p);
  std::filesystem::path dir_;
};

// A constant 1, a gain k (the diagram parameter, default 1) and an mse of the gain's output
// against the constant: the metric "err" is 100 (1 - k)^2 after the first sample.
extern const char* const kGainMse;
// 1 / (t - 0.5) sampled every 0.1 s into the scope "log", 1 s: infinite at t = 0.5 (the run
// stops there with run.nonfinite, block 'inv', after the rows at 0 ... 0.4).
extern const char* const kInfiniteAtHalf;

}  // namespace blockflow::testing
