#pragma once
// `blockflow test`: runs diagrams and compares every scope with its golden trace
// (docs/regression-tests.md).
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace blockflow::cli {

struct TestOptions {
  std::vector<std::string> paths;
  bool update = false;
  int jobs = 1;
  bool quiet = false;
};

void add_test_command(CLI::App& app, TestOptions& options);
int run_test_command(const TestOptions& options);  // 0 all pass, 1 any differs, 2 usage

}  // namespace blockflow::cli
