#include "blockflow/plugin_loader.h"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <regex>

#include "blockflow/plugin_api.h"

namespace blockflow {

namespace fs = std::filesystem;

const char* engine_build_fingerprint() { return BLOCKFLOW_BUILD_FINGERPRINT; }

namespace {

struct DlClose {
  void operator()(void* h) const {
    if (h) dlclose(h);
  }
};
using Handle = std::unique_ptr<void, DlClose>;

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

// dlerror() often starts with the path we already print; keep only the reason.
std::string dl_reason(const fs::path& lib) {
  const char* e = dlerror();
  std::string s = e ? e : "unknown error";
  const std::string prefix = lib.string() + ": ";
  if (s.rfind(prefix, 0) == 0) s = s.substr(prefix.size());
  return s;
}

bool valid_plugin_name(const char* name) {
  if (!name) return false;
  static const std::regex re("[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}");
  return std::regex_match(name, re) && std::strcmp(name, "builtin") != 0;
}

bool valid_version(const char* v) {
  if (!v) return false;
  const std::size_t n = std::strlen(v);
  if (n == 0 || n > 64) return false;
  return std::all_of(v, v + n, [](unsigned char c) { return c >= 0x20 && c < 0x7f; });
}

std::string join(const std::vector<fs::path>& v) {
  std::string s;
  for (const auto& p : v) s += (s.empty() ? "" : ", ") + p.string();
  return s;
}

}  // namespace

PluginLoader::PluginLoader(Registry& registry) : PluginLoader(registry, search_path_from_environment()) {}

PluginLoader::PluginLoader(Registry& registry, std::vector<fs::path> search_path)
    : registry_(registry), search_path_(std::move(search_path)) {}

std::vector<fs::path> PluginLoader::search_path_from_environment() {
  std::vector<fs::path> out;
  const char* env = std::getenv("BLOCKFLOW_PLUGIN_PATH");
  if (!env) return out;
  std::string s = env;
  std::size_t start = 0;
  while (start <= s.size()) {
    std::size_t colon = s.find(':', start);
    if (colon == std::string::npos) colon = s.size();
    // An empty entry would mean "the current folder" in PATH-like variables; here it means
    // nothing, so that a stray ':' never makes blockflow load whatever lies where it is run.
    if (colon > start) out.emplace_back(s.substr(start, colon - start));
    start = colon + 1;
  }
  return out;
}

bool PluginLoader::load(const PluginRef& ref, Diagnostics& diags) {
  auto fail = [&](const std::string& id, const std::string& message) {
    diags.add(id, ref.pointer, message, ref.line);
    return false;
  };
  std::error_code ec;
  const fs::path base = ref.base.empty() ? fs::current_path(ec) : ref.base;
  const std::string base_text = ref.base.empty() ? "the current folder" : ref.base.string();

  // ---- find the file ----
  fs::path lib;
  if (ref.name.empty()) return fail("plugin.not_found", "an empty plugin library name");
  if (ref.name.find('/') != std::string::npos) {
    lib = fs::path(ref.name).is_absolute() ? fs::path(ref.name) : base / ref.name;
    lib = lib.lexically_normal();
    if (!fs::exists(lib, ec)) {
      std::string msg = "plugin library " + lib.string() + ": no such file";
      if (fs::path(ref.name).is_relative()) msg += " (" + quoted(ref.name) + " is relative to " + base_text + ")";
      return fail("plugin.not_found", msg);
    }
  } else {
    // A relative folder of the search path is relative to the current folder, whoever asks:
    // the path is the process's (an environment variable), not the diagram's.
    const fs::path cwd = fs::current_path(ec);
    for (const auto& dir : search_path_) {
      const fs::path candidate = (dir.is_absolute() ? dir : cwd / dir) / ref.name;
      if (fs::exists(candidate, ec)) {
        lib = candidate.lexically_normal();
        break;
      }
    }
    if (lib.empty()) {
      std::string msg = "plugin library " + quoted(ref.name) + ": ";
      msg += search_path_.empty() ? "not found: a name without a '/' is looked up in BLOCKFLOW_PLUGIN_PATH, which is not set"
                                  : "not found in BLOCKFLOW_PLUGIN_PATH (" + join(search_path_) + ")";
      if (fs::exists(base / ref.name, ec))
        msg += "; to load " + (base / ref.name).string() + ", write " + quoted("./" + ref.name);
      else if (!ref.base.empty() && fs::exists(cwd / ref.name, ec))  // a diagram's plugin, found in the current folder
        msg += "; to load " + (cwd / ref.name).lexically_normal().string() + ", write its path relative to the diagram's folder, " +
               quoted(fs::path(cwd / ref.name).lexically_normal().lexically_relative(fs::absolute(base, ec).lexically_normal()).string());
      return fail("plugin.not_found", msg);
    }
  }
  lib = fs::weakly_canonical(fs::absolute(lib, ec), ec);
  const std::string who = "plugin library " + lib.string();
  if (!fs::is_regular_file(lib, ec)) return fail("plugin.not_loadable", who + ": not a file; expected a shared library (.so)");
  for (const auto& p : loaded_)
    if (p.library == lib) return true;  // asked for twice (--plugin and the diagram): once is enough

  // ---- open it ----
  dlerror();
  Handle handle(dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL));
  if (!handle) {
    std::string reason = dl_reason(lib);
    // Only for a symbol that blockflow or the standard library defines (its mangled name begins
    // with namespace blockflow or std), not for one of the plugin's own that takes such a type.
    const auto sym = reason.find("undefined symbol: ");
    const std::string symbol = sym == std::string::npos ? "" : reason.substr(sym + 18);
    static const std::regex ours("_Z(N[KVRO]*|T[VISH]N?|)(9blockflow|St)[^ ]*");
    if (std::regex_match(symbol, ours))
      reason += " (an undefined symbol of blockflow or of the C++ standard library usually means the plugin was built "
                "against another blockflow version or with another compiler or _GLIBCXX_USE_CXX11_ABI; rebuild it "
                "against this blockflow)";
    return fail("plugin.not_loadable", who + ": cannot be loaded as a shared library: " + reason);
  }
  dlerror();
  void* sym = dlsym(handle.get(), BLOCKFLOW_PLUGIN_ENTRY_NAME);
  if (!sym)
    return fail("plugin.no_entry_point", who + ": has no entry point " BLOCKFLOW_PLUGIN_ENTRY_NAME
                                                "(); a plugin defines it with BLOCKFLOW_PLUGIN(name, version, register_fn) "
                                                "from blockflow/plugin_api.h");
  // POSIX guarantees that a data pointer from dlsym converts to a function pointer.
  auto entry = reinterpret_cast<BlockflowPluginEntryFn>(sym);
  const BlockflowPluginInfo* info = nullptr;
  try {
    info = entry();
  } catch (...) {
    return fail("plugin.invalid", who + ": " BLOCKFLOW_PLUGIN_ENTRY_NAME "() threw an exception");
  }
  if (!info) return fail("plugin.invalid", who + ": " BLOCKFLOW_PLUGIN_ENTRY_NAME "() returned no plugin description");

  // ---- is it built for this engine? (the first two fields have the same place in every version) ----
  if (info->api_version != BLOCKFLOW_PLUGIN_API_VERSION)
    return fail("plugin.api_version", who + ": built for blockflow plugin API version " + std::to_string(info->api_version) +
                                          "; this blockflow (" BLOCKFLOW_VERSION ") loads plugin API version " +
                                          std::to_string(BLOCKFLOW_PLUGIN_API_VERSION) +
                                          "; rebuild the plugin against this blockflow");
  if (info->struct_size != sizeof(BlockflowPluginInfo))
    return fail("plugin.struct_size", who + ": its BlockflowPluginInfo is " + std::to_string(info->struct_size) +
                                          " bytes; plugin API version " + std::to_string(BLOCKFLOW_PLUGIN_API_VERSION) +
                                          " has " + std::to_string(sizeof(BlockflowPluginInfo)) +
                                          "; rebuild the plugin against this blockflow");
  const char* mine = engine_build_fingerprint();
  if (!info->fingerprint || std::strcmp(info->fingerprint, mine) != 0)
    return fail("plugin.fingerprint", who + ": built with " + quoted(info->fingerprint ? info->fingerprint : "(none)") +
                                          "; this blockflow was built with " + quoted(mine) +
                                          "; rebuild the plugin with the same compiler and libraries");
  if (!valid_plugin_name(info->name))
    return fail("plugin.invalid", who + ": plugin name " + quoted(info->name ? info->name : "(none)") +
                                      " is not valid; expected letters, digits, '_', '-', '.' (at most 64), not \"builtin\"");
  const std::string name = info->name;
  if (!valid_version(info->version))
    return fail("plugin.invalid", who + " (plugin " + quoted(name) + "): expected a version of 1 to 64 printable characters");
  if (!info->register_blocks)
    return fail("plugin.invalid", who + " (plugin " + quoted(name) + "): has no register_blocks function");
  for (const auto& p : loaded_)
    if (p.name == name)
      return fail("plugin.duplicate_name", who + ": plugin name " + quoted(name) + " is already used by " + p.library.string());

  // ---- register, all or nothing ----
  const std::string refused = "; none of its block types was registered";
  const std::string whose = who + " (plugin " + quoted(name) + "): ";
  std::vector<std::string> types;
  {
    // Destroyed before `handle` on every path: its factories are code in the library.
    Registry scratch;
    scratch.set_current_owner(name);
    try {
      info->register_blocks(scratch);
    } catch (const DiagramError& e) {  // Registry::add refused a type (duplicate within the plugin, bad schema)
      const Diagnostic& d = e.diagnostics().front();
      return fail(d.id, whose + d.message + refused);
    } catch (const std::exception& e) {
      return fail("plugin.register", whose + "register_blocks threw: " + e.what() + refused);
    } catch (...) {
      return fail("plugin.register", whose + "register_blocks threw an exception that is not a std::exception" + refused);
    }
    for (const auto* t : scratch.types()) types.push_back(t->type);
    try {
      registry_.merge_from(scratch);
    } catch (const DiagramError& e) {
      return fail(e.diagnostics().front().id, whose + e.diagnostics().front().message + refused);
    }
  }
  registry_.keep_alive(std::shared_ptr<void>(handle.release(), DlClose{}));
  loaded_.push_back({name, info->version, lib, std::move(types)});
  return true;
}

}  // namespace blockflow
