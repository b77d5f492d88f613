// A shared library that is not a blockflow plugin: it has no blockflow_plugin_info().
extern "C" __attribute__((visibility("default"))) int some_other_library_function() { return 42; }
