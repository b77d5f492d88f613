// The step loop does no heap allocation. This binary replaces malloc and its relatives (calloc,
// realloc, aligned_alloc, memalign, posix_memalign) and every form of the global operator new
// with ones that count while counting is switched on -- so an allocation is seen whether it comes
// through operator new or straight from malloc, as Eigen's dynamic-size temporaries do -- and
// runs every diagram under diagrams/ -- found when the test runs, so a diagram added later is
// covered without a change here -- the way `blockflow run` does (the diagram's plugins loaded,
// CSV files written to a temporary folder): a first, short advance_to lets every buffer reach its
// size, then counting covers advance_to(t_end), outputs, solver stages, updates and observers.
#include <execinfo.h>
#include <Eigen/Dense>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include "blockflow/diagram_builder.h"
#include "blockflow/observer.h"
#include "blockflow/plugin_loader.h"
#include "blockflow/registry.h"
#include "blockflow/simulator.h"

// Counting happens at the bottom, in malloc and its relatives, replaced here (glibc's own
// implementations stay reachable as __libc_malloc and friends): so an allocation is seen whether
// it comes through operator new or straight from malloc, as Eigen's dynamic-size temporaries do.
// Under AddressSanitizer (tools/test --sanitize) malloc belongs to the sanitizer: only operator
// new is counted there, and the malloc self-test is skipped.
#if defined(__SANITIZE_ADDRESS__)
#define BLOCKFLOW_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BLOCKFLOW_COUNT_MALLOC 0
#endif
#endif
#ifndef BLOCKFLOW_COUNT_MALLOC
#define BLOCKFLOW_COUNT_MALLOC 1
#endif

#if BLOCKFLOW_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);
}
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long long> g_allocations{0};
bool g_backtraces = false;  // BLOCKFLOW_ALLOC_BACKTRACE=1: print where each counted call came from

void count(std::size_t n) noexcept {
  if (!g_counting.load(std::memory_order_relaxed)) return;
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (g_backtraces) {
    g_counting = false;  // backtrace() may allocate the first time
    void* frames[32];
    const int depth = backtrace(frames, 32);
    std::fprintf(stderr, "allocation of %zu bytes in the step loop:\n", n);
    backtrace_symbols_fd(frames, depth, 2);
    g_counting = true;
  }
}

// operator new's storage: counted by malloc, or here when malloc is not ours.
void* aligned(std::size_t n, std::size_t align) noexcept {
  if (!BLOCKFLOW_COUNT_MALLOC) count(n);
  if (n == 0) n = 1;
  if (align <= alignof(std::max_align_t)) return std::malloc(n);
  return std::aligned_alloc(align, (n + align - 1) / align * align);
}
void* aligned_or_throw(std::size_t n, std::size_t align = 0) {
  if (void* p = aligned(n, align)) return p;
  throw std::bad_alloc();
}
}  // namespace

#if BLOCKFLOW_COUNT_MALLOC
extern "C" {
void* malloc(std::size_t n) {
  count(n);
  return __libc_malloc(n);
}
void* calloc(std::size_t k, std::size_t n) {
  count(k * n);
  return __libc_calloc(k, n);
}
void* realloc(void* p, std::size_t n) {
  count(n);
  return __libc_realloc(p, n);
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  count(n);
  return __libc_memalign(align, n);
}
void* memalign(std::size_t align, std::size_t n) {
  count(n);
  return __libc_memalign(align, n);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  count(n);
  void* p = __libc_memalign(align, n);
  if (!p) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) { __libc_free(p); }
}
#endif

void* operator new(std::size_t n) { return aligned_or_throw(n); }
void* operator new[](std::size_t n) { return aligned_or_throw(n); }
void* operator new(std::size_t n, std::align_val_t a) { return aligned_or_throw(n, static_cast<std::size_t>(a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return aligned_or_throw(n, static_cast<std::size_t>(a)); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return aligned(n, 0); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return aligned(n, 0); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return aligned(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return aligned(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace bf = blockflow;
namespace fs = std::filesystem;

namespace {

// Counts the operator new calls made by f.
template <class F>
long long allocations_in(F&& f) {
  g_allocations = 0;
  g_counting = true;
  try {
    f();
  } catch (...) {
    g_counting = false;
    throw;
  }
  g_counting = false;
  return g_allocations.load();
}

// Every *.json under diagrams/, skipping the golden folders named "expected" (as blockflow test does).
std::vector<fs::path> diagram_files() {
  std::vector<fs::path> found;
  const fs::path root = fs::path(BLOCKFLOW_SOURCE_DIR) / "diagrams";
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    if (it->is_directory() && it->path().filename() == "expected") {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file() && it->path().extension() == ".json") found.push_back(it->path());
  }
  std::sort(found.begin(), found.end());
  return found;
}

std::vector<double>* volatile g_vector_sink;
double* volatile g_array_sink;

TEST(AllocationCounter, counts_operator_new) {
  const long long n = allocations_in([] {
    g_vector_sink = new std::vector<double>(10);  // the vector and its buffer
    g_array_sink = new double[5];
  });
  delete g_vector_sink;
  delete[] g_array_sink;
  EXPECT_EQ(n, 3);
}

// Eigen's dynamic-size storage calls malloc itself, not operator new: counted all the same.
Eigen::VectorXd* volatile g_eigen_sink;
TEST(AllocationCounter, counts_eigen_temporaries_and_malloc) {
  if (!BLOCKFLOW_COUNT_MALLOC) GTEST_SKIP() << "malloc is the sanitizer's in this build";
  Eigen::VectorXd a = Eigen::VectorXd::Ones(8), b = Eigen::VectorXd::Ones(8);
  const long long n = allocations_in([&] {
    g_eigen_sink = new Eigen::VectorXd(a + b);  // the object (operator new) and its storage (malloc)
    void* p = std::malloc(16);
    std::free(p);
  });
  delete g_eigen_sink;
  EXPECT_EQ(n, 3);
}

TEST(StepLoop, allocates_nothing_after_the_first_step_in_any_diagram) {
  g_backtraces = std::getenv("BLOCKFLOW_ALLOC_BACKTRACE") != nullptr;
  const std::vector<fs::path> files = diagram_files();
  ASSERT_FALSE(files.empty()) << "no diagrams under " << BLOCKFLOW_SOURCE_DIR << "/diagrams";
  const fs::path out = fs::temp_directory_path() / ("blockflow_alloc_test_" + std::to_string(getpid()));
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    bf::Registry registry;
    bf::register_builtin_blocks(registry);
    bf::PluginLoader loader(registry);
    bf::LoadOptions options;
    options.defer_errors = true;
    bf::DiagramSpec spec;
    std::unique_ptr<bf::Diagram> diagram;
    try {
      spec = bf::load_diagram_file(file, options);
      bf::Diagnostics problems;
      for (const auto& p : spec.plugins) loader.load(p, problems);
      problems.throw_if_any();
      diagram = bf::build_diagram(spec, registry);
    } catch (const bf::DiagramError& e) {
      ADD_FAILURE() << "does not build, so its step loop cannot be checked: " << e.what();
      continue;
    }
    // Interpreted, and in compiled mode (docs/compiled.md; the compiler runs in the constructor).
    for (const bool compiled : {false, true}) {
      SCOPED_TRACE(compiled ? "compiled" : "interpreted");
      bf::SimulationSettings settings = spec.simulation;
      settings.compiled = compiled;
      bf::CsvObserver csv(out / (spec.name + (compiled ? "_compiled" : "")));
      bf::Simulator sim(*diagram, settings);
      sim.add_observer(&csv);
      const double t_end = spec.simulation.t_end;
      sim.advance_to(1e-6 * t_end);  // the first step: buffers reach their size
      const long long first = sim.major_steps();
      const long long n = allocations_in([&] { sim.advance_to(t_end); });
      EXPECT_EQ(n, 0) << n << " allocations in " << sim.major_steps() - first
                      << " major steps after the first (BLOCKFLOW_ALLOC_BACKTRACE=1 prints where)";
      EXPECT_EQ(sim.context().t, t_end);
      csv.commit();
      std::printf("%-50s %-11s %8lld major steps, %lld allocations after the first step\n", file.string().c_str(),
                  compiled ? "compiled" : "interpreted", sim.major_steps() - first, n);
    }
  }
  std::error_code ec;
  fs::remove_all(out, ec);
}

}  // namespace
