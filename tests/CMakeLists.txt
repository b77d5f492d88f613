find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(plugins)  # sets BLOCKFLOW_TEST_PLUGIN_DIR, BLOCKFLOW_TEST_PLUGINS

# One executable for the unit and engine tests keeps link time low on small CI machines;
# ctest still lists every test case separately.
file(GLOB BLOCKFLOW_TEST_SOURCES CONFIGURE_DEPENDS unit/*.cpp engine/*.cpp support/*.cpp bench/*.cpp)
add_executable(blockflow_tests ${BLOCKFLOW_TEST_SOURCES})
target_include_directories(blockflow_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(blockflow_tests PRIVATE blockflow_blocks blockflow_engine blockflow_baselines blockflow_bench_support
                                              GTest::gtest GTest::gtest_main)
target_compile_definitions(blockflow_tests PRIVATE
  BLOCKFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  BLOCKFLOW_CLI="$<TARGET_FILE:blockflow>")
# Only the plugin tests need to know where the test plugins are (a target-wide definition would
# recompile every test file when it changes).
set_source_files_properties(engine/plugin_test.cpp engine/block_failure_test.cpp PROPERTIES
  COMPILE_DEFINITIONS BLOCKFLOW_TEST_PLUGIN_DIR="${BLOCKFLOW_TEST_PLUGIN_DIR}")
add_dependencies(blockflow_tests blockflow ${BLOCKFLOW_TEST_PLUGINS})
gtest_discover_tests(blockflow_tests DISCOVERY_TIMEOUT 60)

# docs/blocks.md is generated from the registry; it must match what the code declares.
add_test(NAME docs.blocks_reference_is_current
         COMMAND sh -c "$<TARGET_FILE:blockflow> blocks --markdown | diff -u ${PROJECT_SOURCE_DIR}/docs/blocks.md - && echo 'docs/blocks.md is current'")

# Every diagram in diagrams/ against its golden trace (docs/regression-tests.md).
add_test(NAME regression.diagrams COMMAND blockflow test -j2 ${PROJECT_SOURCE_DIR}/diagrams)

# Invalid diagrams that validate and run must refuse cleanly: exit 2, the expected error id, no
# crash, no output folder (tests/bad/README.md; engine weaknesses are "known-bug" lines there).
add_test(NAME bad_diagrams.rejected COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/bad/check.sh $<TARGET_FILE:blockflow>)
set_tests_properties(bad_diagrams.rejected PROPERTIES TIMEOUT 1200)

# The whole out-of-tree path: install into a temporary prefix, build examples/plugin/ against
# it as its own CMake project, run its diagram with the installed CLI, check the numbers.
add_test(NAME plugin.install_build_and_run_example
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/plugin_install_test.sh ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(plugin.install_build_and_run_example PROPERTIES TIMEOUT 300)

# The step loop allocates nothing: its own binary, because it replaces the global operator new to
# count calls; it runs every diagram under diagrams/ (found when it runs).
add_executable(blockflow_alloc_tests alloc/step_alloc_test.cpp)
target_link_libraries(blockflow_alloc_tests PRIVATE blockflow_blocks blockflow_engine GTest::gtest GTest::gtest_main)
target_compile_definitions(blockflow_alloc_tests PRIVATE BLOCKFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(blockflow_alloc_tests DISCOVERY_TIMEOUT 60)

# Scopes stream to disk through a bounded buffer: ten times the steps, no more memory. 1e5 and 1e6
# steps of the open loop here (about a second); tools/bench measures 1e5 against 1e7.
add_test(NAME memory.peak_rss_does_not_grow_with_the_run
         COMMAND sh ${PROJECT_SOURCE_DIR}/bench/peak_memory.sh $<TARGET_FILE:blockflow> $<TARGET_FILE:blockflow_peak_rss>
                 ${PROJECT_SOURCE_DIR}/diagrams/dc_motor_open_loop.json 0.001 100000 1000000)
