#include "engine_runs.h"

#include <algorithm>

namespace blockflow::bench {

const Registry& builtin_registry() {
  static const Registry* registry = [] {
    auto* r = new Registry();
    register_builtin_blocks(*r);
    return r;
  }();
  return *registry;
}

LoadedDiagram load_diagram(const std::filesystem::path& file, double t_end) {
  LoadOptions options;
  if (t_end > 0.0) options.t_end = t_end;
  LoadedDiagram d;
  d.spec = load_diagram_file(file, options);
  d.diagram = build_diagram(d.spec, builtin_registry());
  return d;
}

LoadedDiagram parse_and_build(const std::string& text, const std::string& name) {
  LoadedDiagram d;
  d.spec = parse_diagram(text, name);
  d.diagram = build_diagram(d.spec, builtin_registry());
  return d;
}

void BufferObserver::on_start(const Diagram& diagram) {
  rows_.resize(diagram.recorders().size());  // a second run keeps the memory of the first
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    rows_[i].clear();
    rows_[i].reserve(static_cast<std::size_t>(reserve_rows_) * (1 + diagram.recorders()[i].columns.size()));
  }
}

void BufferObserver::on_record(int recorder, double t, std::span<const double> row) {
  std::vector<double>& r = rows_[recorder];
  r.push_back(t);
  r.insert(r.end(), row.begin(), row.end());
}

std::string gain_chain_json(int n, long long steps) {
  std::string s;
  s.reserve(static_cast<std::size_t>(n) * 110 + 1000);
  s += R"({"blockflow": 1, "name": "gain_chain_)" + std::to_string(n) + R"(",
  "simulation": {"t_end": )" + std::to_string(static_cast<double>(steps) * 0.01) + R"(, "solver": "rk4"},
  "blocks": [
    {"id": "src", "type": "sine", "params": {"amplitude": 1, "frequency": 1, "period": 0.01}},
)";
  for (int i = 1; i <= n; ++i) s += R"(    {"id": "g)" + std::to_string(i) + R"(", "type": "gain", "params": {"k": 1}},)" "\n";
  s += R"(    {"id": "log", "type": "scope", "params": {"period": 0.01}}
  ],
  "connections": [
    {"from": "src.y", "to": "g1.u"},
)";
  for (int i = 1; i < n; ++i)
    s += R"(    {"from": "g)" + std::to_string(i) + R"(.y", "to": "g)" + std::to_string(i + 1) + R"(.u"},)" "\n";
  s += R"(    {"from": "g)" + std::to_string(n) + R"(.y", "to": "log.u1"}
  ]
})";
  return s;
}

std::filesystem::path source_dir() { return BLOCKFLOW_SOURCE_DIR; }

}  // namespace blockflow::bench
