cmake_minimum_required(VERSION 3.25)
project(blockflow VERSION 0.4.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BLOCKFLOW_BUILD_TESTS "Build the test suite" ON)
# The benchmarks (bench/, Google Benchmark, run by tools/bench) measure optimised code only, so
# they are built by default in Release builds and not otherwise.
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  set(BLOCKFLOW_BENCH_DEFAULT ON)
else()
  set(BLOCKFLOW_BENCH_DEFAULT OFF)
endif()
option(BLOCKFLOW_BUILD_BENCH "Build the benchmarks (needs Google Benchmark, libbenchmark-dev)" ${BLOCKFLOW_BENCH_DEFAULT})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)
# No a * b + c fused into one rounding behind our back (g++ contracts by default where the target
# has FMA, e.g. with -march=native): results then do not depend on how a loop was unrolled or
# inlined (the neural blocks' compiled-size copies equal their generic copy to the bit).
add_compile_options(-ffp-contract=off)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # GCC 12 false positive on std::string concatenation at -O2 (GCC bug 105329)
  add_compile_options(-Wno-restrict)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# ---- engine: knows blocks, diagrams, solvers; nothing about any application ----
# blockflow/version.h is generated so that installed headers carry the version themselves.
configure_file(engine/include/blockflow/version.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/include/blockflow/version.h @ONLY)
file(GLOB BLOCKFLOW_ENGINE_SOURCES CONFIGURE_DEPENDS engine/src/*.cpp engine/src/solvers/*.cpp)
add_library(blockflow_engine SHARED ${BLOCKFLOW_ENGINE_SOURCES})
add_library(blockflow::engine ALIAS blockflow_engine)
target_include_directories(blockflow_engine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/engine/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The public headers use C++20 (<span>); consumers of the installed package inherit it.
target_compile_features(blockflow_engine PUBLIC cxx_std_20)
# A shared library's functions may be interposed by default, so the compiler calls even the
# engine's own helpers through the PLT and never inlines them into the step loop. Nothing
# interposes them; say so.
target_compile_options(blockflow_engine PRIVATE -fno-semantic-interposition)
# The fixed-step solvers' loops run over a few states just written one by one by the blocks:
# vector loads of them stall on store forwarding and cost more than the arithmetic they save.
set_source_files_properties(engine/src/solvers/fixed_step.cpp PROPERTIES COMPILE_OPTIONS -fno-tree-vectorize)
target_link_libraries(blockflow_engine PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json
                                        PRIVATE spdlog::spdlog ${CMAKE_DL_LIBS})
# EXPORT_NAME: the installed package spells the target blockflow::engine, like the alias here.
set_target_properties(blockflow_engine PROPERTIES OUTPUT_NAME blockflow VERSION ${PROJECT_VERSION}
                                                  EXPORT_NAME engine)

# ---- built-in blocks: registered through the same call a plugin uses ----
file(GLOB_RECURSE BLOCKFLOW_BLOCK_SOURCES CONFIGURE_DEPENDS blocks/*.cpp)
# A shared library of its own (libblockflow_blocks), installed beside libblockflow: a program
# that embeds the engine links blockflow::blocks for register_builtin_blocks() (registry.h);
# plugins link only blockflow::engine. The engine itself knows no block type.
add_library(blockflow_blocks SHARED ${BLOCKFLOW_BLOCK_SOURCES})
add_library(blockflow::blocks ALIAS blockflow_blocks)
# As for the engine: without it a block's own helpers (the backlash's play operator) are
# called through the PLT, never inlined.
target_compile_options(blockflow_blocks PRIVATE -fno-semantic-interposition)
# The blocks' own headers are for the build tree (tests, benchmarks); none is installed.
target_include_directories(blockflow_blocks PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/blocks>)
target_link_libraries(blockflow_blocks PUBLIC blockflow_engine)
# INSTALL_RPATH: the installed library finds libblockflow beside itself, also when a program
# dlopen()s it or links it alone.
set_target_properties(blockflow_blocks PROPERTIES VERSION ${PROJECT_VERSION} EXPORT_NAME blocks INSTALL_RPATH "$ORIGIN")

# ---- command-line tool ----
file(GLOB BLOCKFLOW_CLI_SOURCES CONFIGURE_DEPENDS tools/blockflow/*.cpp)
add_executable(blockflow ${BLOCKFLOW_CLI_SOURCES})
target_link_libraries(blockflow PRIVATE blockflow_blocks blockflow_engine CLI11::CLI11 spdlog::spdlog)
# The installed CLI finds the installed libblockflow relative to itself, wherever P is.
file(RELATIVE_PATH BLOCKFLOW_BIN_TO_LIB ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
set_target_properties(blockflow PROPERTIES INSTALL_RPATH "$ORIGIN/${BLOCKFLOW_BIN_TO_LIB}")

# ---- plugins: blockflow_add_plugin(), also used by the test tree's plugins ----
include(cmake/blockflowPlugin.cmake)

# ---- install: headers, libblockflow, the CLI, and a CMake package (find_package(blockflow)) ----
set(BLOCKFLOW_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/blockflow)
install(TARGETS blockflow_engine blockflow_blocks EXPORT blockflowTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS blockflow RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY engine/include/blockflow DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/include/blockflow/version.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/blockflow)
install(EXPORT blockflowTargets NAMESPACE blockflow:: DESTINATION ${BLOCKFLOW_CMAKE_DIR})
# The larger plugin example of docs/plugins.md, for users of an installed blockflow without the sources.
install(DIRECTORY examples/plugin DESTINATION ${CMAKE_INSTALL_DATADIR}/blockflow/examples PATTERN build EXCLUDE PATTERN out EXCLUDE)
configure_package_config_file(cmake/blockflowConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/blockflowConfig.cmake
  INSTALL_DESTINATION ${BLOCKFLOW_CMAKE_DIR} PATH_VARS CMAKE_INSTALL_BINDIR)
# A plugin is checked against the exact engine version at load time (the build fingerprint);
# SameMinorVersion only decides which installed blockflow find_package accepts.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/blockflowConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/blockflowConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/blockflowConfigVersion.cmake
              cmake/blockflowPlugin.cmake
        DESTINATION ${BLOCKFLOW_CMAKE_DIR})

# The hand-written baselines are built for the tests as well as for the benchmarks: the tests check
# that each computes what the engine computes.
if(BLOCKFLOW_BUILD_TESTS OR BLOCKFLOW_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(BLOCKFLOW_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# libFuzzer target for the loader and builder (tools/fuzz): needs clang.
option(BLOCKFLOW_FUZZ "Build the libFuzzer target (clang only)" OFF)
if(BLOCKFLOW_FUZZ)
  add_executable(diagram_fuzzer tests/fuzz/diagram_fuzzer.cpp)
  target_link_libraries(diagram_fuzzer PRIVATE blockflow_blocks blockflow_engine)
  target_link_options(diagram_fuzzer PRIVATE -fsanitize=fuzzer)
endif()
