# Hand-written baselines (plain C++ and Eigen fixed-size types, no engine) and the engine side of
# their comparison; both are also used by the tests, which check that the two compute the same.
add_library(blockflow_baselines STATIC baseline_open_loop.cpp baseline_direct.cpp)
target_include_directories(blockflow_baselines PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(blockflow_baselines PUBLIC Eigen3::Eigen)

add_library(blockflow_bench_support STATIC engine_runs.cpp)
target_include_directories(blockflow_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(blockflow_bench_support PUBLIC blockflow_blocks blockflow_engine)
target_compile_definitions(blockflow_bench_support PRIVATE BLOCKFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Peak resident memory of a command (its ru_maxrss), for the bounded-memory measurement
# (bench/peak_memory.sh, used by a test and by tools/bench).
add_executable(blockflow_peak_rss peak_rss.cpp)

if(BLOCKFLOW_BUILD_BENCH)
  find_package(benchmark QUIET)
endif()
if(BLOCKFLOW_BUILD_BENCH AND NOT benchmark_FOUND)
  message(STATUS "Google Benchmark (libbenchmark-dev) not found: the benchmarks are not built (tools/bench installs it)")
elseif(BLOCKFLOW_BUILD_BENCH)
  file(GLOB BLOCKFLOW_BENCH_SOURCES CONFIGURE_DEPENDS bench_*.cpp)
  add_executable(blockflow_bench ${BLOCKFLOW_BENCH_SOURCES})
  target_link_libraries(blockflow_bench PRIVATE blockflow_baselines blockflow_bench_support benchmark::benchmark)
endif()
