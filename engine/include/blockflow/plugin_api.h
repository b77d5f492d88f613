#pragma once
// The plugin API: how a shared library adds block types to blockflow (guide: docs/plugins.md).
//
// A plugin is a shared library (a CMake MODULE, see blockflow_add_plugin) that defines its
// blocks exactly as the built-in ones are defined -- a Block subclass (block.h), a
// BlockTypeInfo with a parameter schema (registry.h, params.h) -- and one registration
// function with the signature of register_builtin_blocks:
//
//   void register_my_blocks(blockflow::Registry& registry) { registry.add(...); }
//   BLOCKFLOW_PLUGIN("my_blocks", "1.0.0", register_my_blocks)
//
// BLOCKFLOW_PLUGIN defines the library's one entry point, the extern "C" function
// blockflow_plugin_info(), which returns a BlockflowPluginInfo. The loader (plugin_loader.h)
// reads the struct's first two fields before anything else, so that a library built for
// another version of this API is refused with both versions named instead of being misread.
//
// Block, Registry and the parameter types are C++ classes that cross the library boundary
// (std::string, std::function, Eigen and nlohmann::json objects), so the plugin and the engine
// must agree on their layout: the build fingerprint records everything that decides it, and the
// loader refuses a plugin whose fingerprint differs from its own.
#include <cstdint>
#include <type_traits>

#include "blockflow/registry.h"
#include "blockflow/version.h"

// Bumped whenever BlockflowPluginInfo or the meaning of its fields changes.
#define BLOCKFLOW_PLUGIN_API_VERSION 1u

// The entry point's name. One name for every API version (the version is inside the struct),
// so that an old or new plugin gets "API version mismatch", not "entry point missing".
#define BLOCKFLOW_PLUGIN_ENTRY_NAME "blockflow_plugin_info"

#define BLOCKFLOW_DETAIL_STR2(x) #x
#define BLOCKFLOW_DETAIL_STR(x) BLOCKFLOW_DETAIL_STR2(x)

#if defined(__clang__)
#define BLOCKFLOW_DETAIL_COMPILER "clang " __clang_version__
#elif defined(__GNUC__)
#define BLOCKFLOW_DETAIL_COMPILER "gcc " __VERSION__
#else
#define BLOCKFLOW_DETAIL_COMPILER "unknown-compiler"
#endif

#if defined(__GLIBCXX__)
#define BLOCKFLOW_DETAIL_STDLIB                                                              \
  "libstdc++ " BLOCKFLOW_DETAIL_STR(_GLIBCXX_RELEASE) " (" BLOCKFLOW_DETAIL_STR(__GLIBCXX__) \
  "), _GLIBCXX_USE_CXX11_ABI=" BLOCKFLOW_DETAIL_STR(_GLIBCXX_USE_CXX11_ABI)
#elif defined(_LIBCPP_VERSION)
#define BLOCKFLOW_DETAIL_STDLIB "libc++ " BLOCKFLOW_DETAIL_STR(_LIBCPP_VERSION) ", abi " BLOCKFLOW_DETAIL_STR(_LIBCPP_ABI_VERSION)
#else
#define BLOCKFLOW_DETAIL_STDLIB "unknown-stdlib"
#endif

// Everything that decides the layout of the types a plugin shares with the engine: compiler,
// C++ standard library with its ABI flag, the Eigen and nlohmann-json headers, and the
// blockflow version. Expanded where it is used, so the engine's copy is what the engine was
// compiled with and a plugin's copy is what the plugin was compiled with.
#define BLOCKFLOW_BUILD_FINGERPRINT                                                              \
  BLOCKFLOW_DETAIL_COMPILER "; " BLOCKFLOW_DETAIL_STDLIB "; Eigen " BLOCKFLOW_DETAIL_STR(         \
      EIGEN_WORLD_VERSION) "." BLOCKFLOW_DETAIL_STR(EIGEN_MAJOR_VERSION) "." BLOCKFLOW_DETAIL_STR( \
      EIGEN_MINOR_VERSION) "; nlohmann_json " BLOCKFLOW_DETAIL_STR(NLOHMANN_JSON_VERSION_MAJOR) "." \
      BLOCKFLOW_DETAIL_STR(NLOHMANN_JSON_VERSION_MINOR) "." BLOCKFLOW_DETAIL_STR(                 \
          NLOHMANN_JSON_VERSION_PATCH) "; blockflow " BLOCKFLOW_VERSION

namespace blockflow {

// The registration callback: the signature of register_builtin_blocks.
using RegisterBlocksFn = void (*)(Registry&);
static_assert(std::is_same_v<decltype(&register_builtin_blocks), RegisterBlocksFn>,
              "built-in blocks and plugins register through the same call");

// The fingerprint this engine was built with (BLOCKFLOW_BUILD_FINGERPRINT inside libblockflow).
const char* engine_build_fingerprint();

}  // namespace blockflow

// What blockflow_plugin_info() returns. Plain data with static storage in the plugin; the
// first two fields keep their place in every future API version.
struct BlockflowPluginInfo {
  std::uint32_t api_version;  // BLOCKFLOW_PLUGIN_API_VERSION the plugin was compiled with
  std::uint32_t struct_size;  // sizeof(BlockflowPluginInfo) in the plugin
  const char* fingerprint;    // BLOCKFLOW_BUILD_FINGERPRINT in the plugin
  const char* name;           // the owner of its block types: letters, digits, '_', '-', '.'
  const char* version;        // the plugin's own version, free text (shown by `blockflow plugins`)
  blockflow::RegisterBlocksFn register_blocks;  // adds the types; may throw to refuse loading
};

using BlockflowPluginEntryFn = const BlockflowPluginInfo* (*)();

#define BLOCKFLOW_PLUGIN_EXPORT __attribute__((visibility("default")))

// Defines the plugin's entry point. Write it once, at namespace scope, in one source file:
//   BLOCKFLOW_PLUGIN("friction", "1.0.0", friction::register_blocks)
#define BLOCKFLOW_PLUGIN(plugin_name, plugin_version, register_fn)                              \
  extern "C" BLOCKFLOW_PLUGIN_EXPORT const BlockflowPluginInfo* blockflow_plugin_info() {         \
    static const BlockflowPluginInfo info = {BLOCKFLOW_PLUGIN_API_VERSION,                      \
                                             static_cast<std::uint32_t>(sizeof(BlockflowPluginInfo)), \
                                             BLOCKFLOW_BUILD_FINGERPRINT, plugin_name, plugin_version, \
                                             static_cast<::blockflow::RegisterBlocksFn>(&register_fn)}; \
    return &info;                                                                               \
  }
