#pragma once
// Small helpers for tests: build and run a diagram given as JSON text, observe in memory.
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

}  // namespace blockflow::testing
