# Plugins for the tests: one that works, and one for every way a library can be refused.
# They go to one folder, whose path the tests get as BLOCKFLOW_TEST_PLUGIN_DIR.
set(BLOCKFLOW_TEST_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/lib PARENT_SCOPE)

blockflow_add_plugin(testgood SOURCES good_plugin.cpp)
target_compile_definitions(testgood PRIVATE TESTGOOD_NAME="testgood" TESTGOOD_TYPE="test_offset")
blockflow_add_plugin(testother SOURCES good_plugin.cpp)
target_compile_definitions(testother PRIVATE TESTGOOD_NAME="testother" TESTGOOD_TYPE="test_offset")
blockflow_add_plugin(testnoentry SOURCES no_entry_point.cpp)
blockflow_add_plugin(testwrongapi SOURCES wrong_abi.cpp)
target_compile_definitions(testwrongapi PRIVATE WRONG_API)
blockflow_add_plugin(testwrongsize SOURCES wrong_abi.cpp)
target_compile_definitions(testwrongsize PRIVATE WRONG_SIZE)
blockflow_add_plugin(testfingerprint SOURCES wrong_abi.cpp)
target_compile_definitions(testfingerprint PRIVATE WRONG_FINGERPRINT)
blockflow_add_plugin(testdup SOURCES duplicate_type.cpp)
blockflow_add_plugin(testthrow SOURCES throwing.cpp)
blockflow_add_plugin(testfaulty SOURCES faulty.cpp)

set(BLOCKFLOW_TEST_PLUGINS testgood testother testnoentry testwrongapi testwrongsize testfingerprint testdup testthrow testfaulty
    PARENT_SCOPE)
set_target_properties(testgood testother testnoentry testwrongapi testwrongsize testfingerprint testdup testthrow testfaulty
                      PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lib)
