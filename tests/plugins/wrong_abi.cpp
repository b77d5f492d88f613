// A plugin entry point whose struct says something this blockflow does not accept, written by
// hand as a plugin built for another blockflow would look. WRONG_API: API version 99;
// WRONG_SIZE: right version, struct of 8 bytes; WRONG_FINGERPRINT: built "with another compiler".
#include <blockflow/plugin_api.h>

namespace {
void register_nothing(blockflow::Registry&) {}
}  // namespace

extern "C" BLOCKFLOW_PLUGIN_EXPORT const BlockflowPluginInfo* blockflow_plugin_info() {
  static const BlockflowPluginInfo info = {
#if defined(WRONG_API)
      99u, sizeof(BlockflowPluginInfo), BLOCKFLOW_BUILD_FINGERPRINT,
#elif defined(WRONG_SIZE)
      BLOCKFLOW_PLUGIN_API_VERSION, 8u, BLOCKFLOW_BUILD_FINGERPRINT,
#elif defined(WRONG_FINGERPRINT)
      BLOCKFLOW_PLUGIN_API_VERSION, sizeof(BlockflowPluginInfo), "gcc 4.8.5; libstdc++ 4 (20150623), _GLIBCXX_USE_CXX11_ABI=0",
#else
#error "define WRONG_API, WRONG_SIZE or WRONG_FINGERPRINT"
#endif
      "testwrong", "0.0.1", &register_nothing};
  return &info;
}
