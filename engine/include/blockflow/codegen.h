#pragma once
// Compiled mode (docs/compiled.md): the engine writes the solver's steps between hits -- the
// stages' derivatives and the major steps at which no discrete rate hits -- and the major step
// at which every rate hits as C++ functions, compiles them and runs them instead of calling the
// blocks one by one. A block takes
// part with its own code through Block::emit_code, which writes statements with the names a
// CodeWriter gives it; a block that writes none runs through its Block interface, called from
// the generated function, so every diagram runs compiled, faster where its blocks have code.
//
// The statements must compute exactly what the block's methods compute, with the same
// operations in the same order: a compiled run gives the same numbers to the bit (the tests
// compare every diagram in both modes). The simplest way to keep that true is to write the
// block's arithmetic once, in a header with inline functions of plain doubles that the
// block's methods call, and to give the same header's text to CodeWriter::prelude (the engine
// compiles the generated file alone, without the build tree's include directories).
#include <string>
#include <vector>

namespace blockflow {

enum class CodePhase {
  Output,       // the block's output(), at a solver stage or a major step
  Derivatives,  // derivatives()
  Update,       // update()
};

class CodeWriter {
 public:
  // Made by the engine for one block and one phase.
  CodeWriter(const int* packed_layout, CodePhase phase, bool in_stage, int block_index);

  CodePhase phase() const { return phase_; }

  // The block's values in the generated function, each an lvalue expression of type double:
  // input and output elements, continuous state, the derivatives (Derivatives only), discrete
  // state (read; in Update, the next state is written into the same names, as update()
  // writes into xd), and the work area.
  std::string in(int port, int element = 0) const;
  std::string out(int port, int element = 0) const;
  int in_width(int port) const;
  int out_width(int port) const;
  std::string x(int i) const;
  std::string xdot(int i) const;
  std::string xd(int i) const;
  std::string work(int i) const;
  // The time of the call (a stage's time inside a solver step).
  std::string t() const { return "t"; }

  // `v` as a C++ literal that reads back as exactly v (hexadecimal floating point; infinities
  // and NaN as expressions).
  static std::string number(double v);

  // One or more statements, in the order written.
  void line(const std::string& statements);
  // Source placed once before the generated function (by `key`: the same key twice is kept
  // once): a kernel header's text, helper functions, constants. Only the standard library may
  // be #included from it.
  void prelude(const std::string& key, const std::string& source);
  // A statement that runs this phase through the block's own method instead, on the same
  // values: for a block's code that finds an error (its method then throws the message the
  // user should see) or a case the code does not cover.
  std::string fallback() const;

  // Filled in by the block, read by the engine.
  const std::string& code() const { return code_; }
  const std::vector<std::pair<std::string, std::string>>& preludes() const { return preludes_; }

 private:
  const int* input(int port) const;
  const int* output(int port) const;
  const int* layout_;
  CodePhase phase_;
  bool in_stage_;
  int block_;
  std::string code_;
  std::vector<std::pair<std::string, std::string>> preludes_;
};

}  // namespace blockflow
