#pragma once
// A diagram file, parsed into plain structs (format: docs/diagram-format.md). Nothing here is
// checked against the Registry yet; DiagramBuilder does that.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "blockflow/errors.h"

namespace blockflow {

inline constexpr int kDiagramFormatVersion = 1;

struct SimulationSettings {
  double t_end = 10.0;           // s
  std::string solver = "rk4";    // euler | rk4 | dopri45
  double max_step = 0.0;         // s; 0: auto (t_end / 1000 for fixed-step, t_end / 50 for dopri45)
  double rtol = 1e-6;            // dopri45
  double atol = 1e-9;            // dopri45
  double min_step = 0.0;         // s; 0: auto (1e-12 * max(1, t_end)); dopri45 fails below it
  double initial_step = 0.0;     // s; 0: auto (dopri45)
  bool compiled = false;         // compiled mode (docs/compiled.md): fixed-step solvers only
};

struct BlockSpec {
  std::string id;
  std::string type;
  nlohmann::json params = nlohmann::json::object();  // $name references resolved
  std::string pointer;                               // "/blocks/3"
  int line = 0;
};

struct PortRef {
  std::string block;
  std::string port;  // empty: the block's only port
  std::string text() const { return port.empty() ? block : block + "." + port; }
};

struct ConnectionSpec {
  PortRef from, to;
  std::string pointer;  // "/connections/2"
  int line = 0;
};

// One plugin library to load (docs/plugins.md#where-blockflow-looks): a path (it has a '/'),
// relative to `base`, or a file name looked up in the folders of BLOCKFLOW_PLUGIN_PATH.
struct PluginRef {
  std::string name;             // as written
  std::filesystem::path base;   // folder relative paths start from (the diagram's); empty: cwd
  std::string pointer;          // where it was asked for, for messages: "/plugins/0", "--plugin"
  int line = 0;
};

struct DiagramSpec {
  int version = kDiagramFormatVersion;
  std::string name;
  std::string description;
  nlohmann::json parameters = nlohmann::json::object();
  SimulationSettings simulation;
  std::vector<BlockSpec> blocks;
  std::vector<ConnectionSpec> connections;
  std::vector<PluginRef> plugins;    // the "plugins" list; the caller loads them before building
  std::filesystem::path source;      // the file, when read from one
  nlohmann::json document;           // the whole (overridden) document, for tools
  std::function<int(const std::string&)> line_of;  // JSON pointer -> line in the file (0: unknown)
  // With LoadOptions::defer_errors: the problems found while reading, reported by
  // build_diagram together with its own, and the ids of the blocks they made unusable.
  std::vector<Diagnostic> deferred;
  std::vector<std::string> broken_blocks;
  // The target blocks of connections that could not be read (already reported): their inputs
  // are not also reported unconnected.
  std::vector<std::string> miswired_blocks;
};

// One `--set` override: "block.param=value" or "param=value" (a diagram parameter). The value
// is read as JSON when it parses as JSON, otherwise as a string.
struct Override {
  std::string target;  // "hold.period" or "Tm"
  nlohmann::json value;
  std::string option = "--set";  // where it came from, as the messages name it
  // "NAME=VALUE" as --set takes it (VALUE: JSON, or a string when it is not JSON). Throws
  // DiagramError cli.set, or json.too_deep for a value nested beyond the file's limit; `option`
  // is where the messages say the text came from.
  static Override parse(const std::string& text, const std::string& option = "--set");
};

struct LoadOptions {
  std::vector<Override> overrides;
  std::optional<double> t_end;
  // Keep going after a problem that does not make the whole file unreadable, so that
  // build_diagram can report every problem at once (what the CLI does). Without it a spec is
  // returned only when it is clean.
  bool defer_errors = false;
};

// Parse text / a file into a spec. Throws DiagramError with every problem found.
DiagramSpec parse_diagram(const std::string& text, const std::string& source_name, const LoadOptions& options = {});
DiagramSpec load_diagram_file(const std::filesystem::path& path, const LoadOptions& options = {});

}  // namespace blockflow
