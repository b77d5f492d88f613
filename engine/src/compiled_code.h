#pragma once
// Compiled mode's two halves inside the engine: the source of a diagram's steps between hits
// and of its major step at which every rate hits, written from the Simulator's plan of what
// each computes, and the shared library compiled from it (docs/compiled.md).
#include <memory>
#include <string>
#include <vector>

#include "blockflow/block.h"
#include "blockflow/compiled_runtime.h"

namespace blockflow::detail {

// One block's call as the generator sees it.
struct CodeCall {
  const Block* block;
  const int* packed;  // its BlockLayout::packed
  int index;          // its block index (what the generated code passes back to Env::call)
  int outputs_begin, outputs_end;
};

// What a step between hits and a major step at which every rate hits compute, in order (the
// Simulator's lists).
struct StepsPlan {
  int continuous_states = 0;
  bool euler = false;                       // else rk4
  std::vector<CodeCall> stage_outputs;      // at each stage, before the derivatives
  std::vector<CodeCall> derivatives;        // the blocks with continuous state
  std::vector<CodeCall> between_outputs;    // the major step between hits: outputs, each checked
  std::vector<CodeCall> between_updates;    // then updates
  std::vector<int> between_recorders;       // then recorders
  std::vector<CodeCall> tick_outputs;       // the major step at which every rate hits: outputs,
  std::vector<std::pair<int, int>> tick_ranges;  // then one check of these signal ranges,
  std::vector<CodeCall> tick_updates;       // updates
  std::vector<int> tick_recorders;          // and recorders
};

struct GeneratedSource {
  std::string text;
  // Block calls written as the blocks' own code, and through the Block interface (Env::call):
  // in the steps between hits (stages and major steps), and in the major step at a hit.
  int between_own = 0, between_interface = 0, tick_own = 0, tick_interface = 0;
};

// Throws whatever a block's emit_code throws (the caller names the block).
GeneratedSource generate_steps(const StepsPlan& plan, const Block** emitting);

// A compiled diagram's code, loaded. Compiling the same source twice in one process loads it
// once (the runs of a benchmark or a sweep in one process share it).
class CompiledCode {
 public:
  // Throws RunError run.compile when the compiler cannot be run or fails (its first lines of
  // output in the message).
  static std::shared_ptr<const CompiledCode> get(const std::string& source);
  ~CompiledCode();
  CompiledCode(const CompiledCode&) = delete;
  CompiledCode& operator=(const CompiledCode&) = delete;
  compiled::StepsFn steps() const { return steps_; }
  compiled::TickFn tick() const { return tick_; }

 private:
  CompiledCode() = default;
  void* handle_ = nullptr;
  compiled::StepsFn steps_ = nullptr;
  compiled::TickFn tick_ = nullptr;
};

// The compiler command (BLOCKFLOW_CXX, or the compiler blockflow was built with) and its flags.
std::vector<std::string> compiler_command();

}  // namespace blockflow::detail
