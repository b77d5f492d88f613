#pragma once
// Every block type, built-in or from a plugin, is a BlockTypeInfo in a Registry: its name, its
// parameter schema and a factory. Built-in blocks register explicitly through
// register_builtin_blocks(Registry&), exactly as a plugin's register_blocks does.
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "blockflow/block.h"
#include "blockflow/errors.h"
#include "blockflow/params.h"

namespace blockflow {

// What a factory receives for one block instance.
struct BlockConfig {
  std::string id;
  Params params;
  // The folder of the diagram file (empty when the diagram did not come from a file): blocks
  // that read files named by a parameter resolve relative names from here.
  std::filesystem::path base_dir;
  // The input port names that the diagram connects, in order of appearance, and the source
  // ("block.port") of each. Blocks with a variable number of inputs (scope, mux, sum) use it
  // to size themselves when no parameter says otherwise.
  std::vector<std::string> connected_inputs;
  std::map<std::string, std::string> input_sources;
  // The output port names that the diagram connects (each once, in order of first appearance;
  // "" when a connection names the block without a port, which means its only output). A block
  // may skip computing an output that nothing reads: no block, scope or observer can see the
  // values of an unconnected output. output_connected(port) is true for a connected port, for
  // every port when a connection names none, and for every port of a config that did not come
  // from build_diagram (outputs_known false: a caller of Registry::create that says nothing).
  std::vector<std::string> connected_outputs;
  bool outputs_known = false;  // set by build_diagram; false: every output counts as connected
  bool output_connected(std::string_view port) const;
  // The highest N among connected inputs named u1, u2, ... (0 when none).
  int highest_numbered_input() const;
};

// k for a port named "u<k>" (k >= 1 written without leading zeros, at most 7 digits: the inputs
// u1 ... un of sum, mux, scope and their like), else 0 ("u0", "U1", "u01", "x").
int input_number(std::string_view port);

using BlockFactory = std::function<std::unique_ptr<Block>(const BlockConfig&)>;

struct PortDoc {
  std::string name;
  std::string width;  // "1", "n", "width of u", ...
  std::string doc;
};

struct BlockTypeInfo {
  std::string type;      // the name used in diagram files, e.g. "zero_order_hold"
  std::string category;  // sources, math, discrete, continuous, sinks, ...
  std::string doc;       // a paragraph: the law, with units
  std::vector<PortDoc> inputs, outputs;
  std::vector<ParamSpec> params;
  BlockFactory factory;
  std::string owner;  // "builtin" or the plugin's name; filled in by the Registry
};

// Factory for a block class constructible from `const Params&` or from `const BlockConfig&`.
template <class T>
BlockFactory make_factory() {
  return [](const BlockConfig& c) -> std::unique_ptr<Block> {
    if constexpr (std::is_constructible_v<T, const BlockConfig&>) {
      return std::make_unique<T>(c);
    } else {
      return std::make_unique<T>(c.params);
    }
  };
}

class Registry {
 public:
  Registry() = default;
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  // Adds a type. Throws DiagramError("registry.duplicate") naming both owners when the name is
  // taken, and ("registry.invalid") for an empty name, a missing factory or a bad schema.
  void add(BlockTypeInfo info);
  const BlockTypeInfo* find(const std::string& type) const;
  // For a type that is not registered: "; did you mean 'dc_motor'?" (the nearest spelling), or
  // "; did you mean: gain, gain_schedule" (the types containing it or contained in it), or "".
  std::string type_hint(const std::string& type) const;
  std::vector<const BlockTypeInfo*> types() const;  // sorted by name

  // Owner recorded for the types added from now on ("builtin" until changed).
  void set_current_owner(std::string owner) { current_owner_ = std::move(owner); }
  const std::string& current_owner() const { return current_owner_; }

  // Fills defaults into raw (already $-resolved) parameter values and checks them against the
  // schema. Problems go to `diags` with pointers under `pointer` (e.g. "/blocks/2/params").
  Params check_params(const BlockTypeInfo& info, const std::string& block_id, const nlohmann::json& raw,
                      const std::string& pointer, Diagnostics& diags) const;

  // check_params + factory. Returns nullptr (with diagnostics) on failure.
  std::unique_ptr<Block> create(const std::string& type, BlockConfig config, const nlohmann::json& raw_params,
                                const std::string& block_pointer, Diagnostics& diags) const;

  // Moves every type of `other` (a plugin's scratch registry) into this one, all or nothing:
  // when any of its names is taken here, throws DiagramError("registry.duplicate") naming both
  // owners and changes nothing. Each type keeps the owner recorded when it was added.
  void merge_from(Registry& other);
  bool empty() const { return types_.empty(); }

  // Opaque things that must outlive every block made from this registry (plugin library
  // handles). Released in reverse order, after the types. build_diagram also hands them to
  // each Diagram it builds, so a Diagram keeps its blocks' code loaded even if it outlives
  // the Registry.
  void keep_alive(std::shared_ptr<void> handle) { keep_alive_.push_back(std::move(handle)); }
  const std::vector<std::shared_ptr<void>>& kept_alive() const { return keep_alive_; }

  ~Registry();

 private:
  std::map<std::string, BlockTypeInfo> types_;
  std::string current_owner_ = "builtin";
  std::vector<std::shared_ptr<void>> keep_alive_;
};

// All built-in block types (blocks/register_builtin_blocks.cpp). Defined in the library
// libblockflow_blocks (CMake target blockflow::blocks), not in libblockflow: a program that
// embeds the engine links both; a plugin links only blockflow::engine and does not call it.
void register_builtin_blocks(Registry& registry);

}  // namespace blockflow
