#pragma once
// Loads plugin libraries (plugin_api.h) into a Registry. Guide: docs/plugins.md.
//
// Where a library is looked for -- nothing else is ever scanned:
//   a name with a '/'     is a path, relative to PluginRef::base (the diagram's folder for the
//                         diagram's "plugins" list, the current folder for --plugin)
//   a name without a '/'  is a file name, looked up in the folders of BLOCKFLOW_PLUGIN_PATH
//                         (colon-separated; empty entries are skipped, never "the current folder";
//                         a relative folder is relative to the current folder)
//
// Each library is opened with dlopen(RTLD_NOW | RTLD_LOCAL): every symbol is resolved at once,
// so a missing one is a load error now rather than a crash later, and the plugin's symbols do
// not leak into other plugins. Its register_blocks runs against a scratch Registry owned by
// the plugin's name; the types are merged into the real one only when the callback returned
// and none of the names is taken, so a refused plugin leaves nothing behind. A loaded library
// is never closed: the Registry keeps its handle (Registry::keep_alive), and so does every
// Diagram built from that Registry, until the last block made by it is destroyed.
//
// Every failure is one Diagnostic naming the library; load() never throws for a bad library.
#include <filesystem>
#include <string>
#include <vector>

#include "blockflow/diagram_spec.h"
#include "blockflow/errors.h"
#include "blockflow/registry.h"

namespace blockflow {

struct LoadedPlugin {
  std::string name, version;       // from its BlockflowPluginInfo
  std::filesystem::path library;   // absolute, canonical
  std::vector<std::string> types;  // the block types it registered, sorted
};

class PluginLoader {
 public:
  // `search_path`: the folders for names without a '/' (default: BLOCKFLOW_PLUGIN_PATH).
  explicit PluginLoader(Registry& registry);
  PluginLoader(Registry& registry, std::vector<std::filesystem::path> search_path);

  // Loads one library, all or nothing. On failure adds one diagnostic (pointer = ref.pointer)
  // and returns false. Loading a library that is already loaded (the same file) does nothing
  // and returns true.
  bool load(const PluginRef& ref, Diagnostics& diags);

  const std::vector<LoadedPlugin>& loaded() const { return loaded_; }
  const std::vector<std::filesystem::path>& search_path() const { return search_path_; }

  // The folders of BLOCKFLOW_PLUGIN_PATH, in order (none when it is unset or empty).
  static std::vector<std::filesystem::path> search_path_from_environment();

 private:
  Registry& registry_;
  std::vector<std::filesystem::path> search_path_;
  std::vector<LoadedPlugin> loaded_;
};

}  // namespace blockflow
