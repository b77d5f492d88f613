#pragma once
// The engine side of the benchmarks and of the engine/baseline tests: load a diagram file with
// the built-in blocks, run it in process, keep what its scopes record in preallocated memory
// (the same work a baseline does when it writes its rows into an array).
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "blockflow/diagram.h"
#include "blockflow/diagram_builder.h"
#include "blockflow/diagram_spec.h"
#include "blockflow/observer.h"
#include "blockflow/registry.h"
#include "blockflow/simulator.h"

namespace blockflow::bench {

// The registry with every built-in block, made once.
const Registry& builtin_registry();

struct LoadedDiagram {
  DiagramSpec spec;
  std::unique_ptr<Diagram> diagram;
};

// Parses and builds a diagram file (throws DiagramError). `t_end`: overrides the file's when > 0.
LoadedDiagram load_diagram(const std::filesystem::path& file, double t_end = 0.0);
// The same from text in the file format.
LoadedDiagram parse_and_build(const std::string& text, const std::string& name = "bench.json");

// Every recorder's rows, one flat array per recorder: {t, column 0, column 1, ...} per row.
// Sized in on_start for the rows the run will write (reserve_rows), so recording is a copy; a
// second run reuses the memory of the first.
class BufferObserver : public Observer {
 public:
  explicit BufferObserver(long long reserve_rows) : reserve_rows_(reserve_rows) {}
  void on_start(const Diagram& diagram) override;
  void on_record(int recorder, double t, std::span<const double> row) override;
  // Rows of recorder `i` (its id is diagram.recorders()[i].id), row-major, 1 + columns wide.
  const std::vector<double>& rows(int i) const { return rows_[i]; }

 private:
  long long reserve_rows_;
  std::vector<std::vector<double>> rows_;
};

// A chain of n gain blocks, src -> g1 -> ... -> gn -> log: a sine sampled every 0.01 s, each gain
// k = 1, a scope recording the last one every 0.01 s; `steps` periods of 0.01 s.
std::string gain_chain_json(int n, long long steps);

// The checkout (BLOCKFLOW_SOURCE_DIR at build time), for diagrams/.
std::filesystem::path source_dir();

}  // namespace blockflow::bench
