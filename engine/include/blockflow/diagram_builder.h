#pragma once
// Checks a diagram once, before time starts, and yields an immutable Diagram:
//   - every connection names existing blocks and ports; one source per input; no unconnected input
//   - port widths resolved (inherited widths propagate along connections) and matched
//   - sample times resolved (inherited ones from the drivers) and the base tick found
//   - execution order sorted by direct feedthrough; an algebraic loop is reported as the whole
//     cycle, port by port
// Every problem is collected; build() throws one DiagramError holding all of them.
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "blockflow/diagram.h"
#include "blockflow/diagram_spec.h"
#include "blockflow/registry.h"

namespace blockflow {

class DiagramBuilder {
 public:
  DiagramBuilder() = default;
  void set_name(std::string name) { name_ = std::move(name); }
  // Pointer -> line in the file (DiagramSpec::line_of), kept by the Diagram for later messages.
  void set_line_of(std::function<int(const std::string&)> f) { line_of_ = std::move(f); }
  // Adds a block made in C++. `pointer` is the JSON pointer used in messages ("/blocks/3").
  void add_block(std::string id, std::unique_ptr<Block> block, std::string pointer = "");
  // Connects "block.port" to "block.port" (a block with one port may omit it).
  void connect(const std::string& from, const std::string& to, std::string pointer = "");
  void connect(PortRef from, PortRef to, std::string pointer = "");
  // Problems found so far (bad ids...) are reported with build()'s.
  void add_diagnostic(Diagnostic d) { diags_.add(std::move(d)); }
  // A block that could not be made (its problem is already reported): connections to or from
  // it are skipped rather than reported as unknown.
  void ignore_block(std::string id) { ignored_.insert(std::move(id)); }
  // A block that a connection with an error of its own (already reported) was meant to feed:
  // its inputs are not also reported unconnected.
  void mark_miswired(std::string id) { miswired_.insert(std::move(id)); }
  // Something the built Diagram must hold until its blocks are destroyed (a plugin library
  // handle from Registry::kept_alive).
  void keep_alive(std::shared_ptr<void> handle) { keep_alive_.push_back(std::move(handle)); }
  std::unique_ptr<Diagram> build();  // single use; throws DiagramError

 private:
  struct Entry {
    std::string id;
    std::unique_ptr<Block> block;
    std::string pointer;
  };
  struct Edge {
    PortRef from, to;
    std::string pointer;
  };
  std::string name_;
  std::function<int(const std::string&)> line_of_;
  std::vector<Entry> entries_;
  std::vector<Edge> edges_;
  Diagnostics diags_;
  std::set<std::string> ignored_;
  std::set<std::string> miswired_;
  std::vector<std::shared_ptr<void>> keep_alive_;
  bool built_ = false;
};

// The whole file path: creates every block through the registry (checking parameters), wires
// the connections, builds. Throws DiagramError with every problem found.
std::unique_ptr<Diagram> build_diagram(const DiagramSpec& spec, const Registry& registry);

}  // namespace blockflow
