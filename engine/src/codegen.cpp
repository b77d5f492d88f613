// Compiled mode: the CodeWriter blocks write with, the generated source of a diagram's steps
// between hits, and the compiler run that turns it into a loaded function (docs/compiled.md).
#include "blockflow/codegen.h"

#include <dlfcn.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <system_error>

#include "blockflow/errors.h"
#include "compiled_code.h"
#include "compiled_runtime_text.h"  // generated: kCompiledRuntimeText, the text of compiled_runtime.h

extern char** environ;

namespace blockflow {

// ---- CodeWriter ----

CodeWriter::CodeWriter(const int* packed_layout, CodePhase phase, bool in_stage, int block_index)
    : layout_(packed_layout), phase_(phase), in_stage_(in_stage), block_(block_index) {}

const int* CodeWriter::input(int port) const {
  if (port < 0 || port >= layout_[BlockLayout::kPackedInputs])
    throw std::out_of_range("CodeWriter::in: no input port " + std::to_string(port));
  return layout_ + BlockLayout::kPackedPorts + 2 * port;
}

const int* CodeWriter::output(int port) const {
  if (port < 0 || port >= layout_[BlockLayout::kPackedOutputs])
    throw std::out_of_range("CodeWriter::out: no output port " + std::to_string(port));
  return layout_ + BlockLayout::kPackedPorts + 2 * (layout_[BlockLayout::kPackedInputs] + port);
}

namespace {
std::string element(const char* buffer, const int* range, int i, const char* what) {
  if (i < 0 || i >= range[1])
    throw std::out_of_range(std::string("CodeWriter: ") + what + " element " + std::to_string(i) + " of " +
                            std::to_string(range[1]));
  return std::string(buffer) + "[" + std::to_string(range[0] + i) + "]";
}
}  // namespace

std::string CodeWriter::in(int port, int e) const { return element("s", input(port), e, "input"); }
std::string CodeWriter::out(int port, int e) const { return element("s", output(port), e, "output"); }
int CodeWriter::in_width(int port) const { return input(port)[1]; }
int CodeWriter::out_width(int port) const { return output(port)[1]; }
std::string CodeWriter::x(int i) const { return element("x", layout_ + BlockLayout::kPackedX, i, "state"); }
std::string CodeWriter::xdot(int i) const {
  if (phase_ != CodePhase::Derivatives) throw std::logic_error("CodeWriter::xdot outside the Derivatives phase");
  return element("xdot", layout_ + BlockLayout::kPackedX, i, "state");
}
std::string CodeWriter::xd(int i) const { return element("xd", layout_ + BlockLayout::kPackedXd, i, "discrete state"); }
std::string CodeWriter::work(int i) const { return element("w", layout_ + BlockLayout::kPackedWork, i, "work"); }

std::string CodeWriter::number(double v) {
  if (std::isnan(v)) return "(__builtin_nan(\"\"))";
  if (std::isinf(v)) return v > 0 ? "(__builtin_inf())" : "(-__builtin_inf())";
  char text[64];
  std::snprintf(text, sizeof text, "%a", v);
  return std::string("(") + text + ")";
}

void CodeWriter::line(const std::string& statements) {
  code_ += "    ";
  code_ += statements;
  code_ += '\n';
}

void CodeWriter::prelude(const std::string& key, const std::string& source) {
  for (const auto& p : preludes_)
    if (p.first == key) return;
  preludes_.emplace_back(key, source);
}

std::string CodeWriter::fallback() const {
  int call = compiled::kMajorOutput;
  switch (phase_) {
    case CodePhase::Output: call = in_stage_ ? compiled::kStageOutput : compiled::kMajorOutput; break;
    case CodePhase::Derivatives: call = compiled::kDerivatives; break;
    case CodePhase::Update: call = compiled::kUpdate; break;
  }
  // At a stage x and xdot are the generated function's own arrays: bf_call_stage hands the
  // block copies in the Env's memory, so that their address never escapes (the compiler keeps
  // them in registers).
  return std::string(in_stage_ ? "bf_call_stage" : "env->call") + "(env, " + std::to_string(call) + ", " +
         std::to_string(block_) + ", t, x, xdot);";
}

namespace detail {

// ---- the generated source ----

namespace {
struct Emitted {
  std::string code;
  std::vector<std::pair<std::string, std::string>> preludes;
  bool own = false;
};

Emitted emit(const CodeCall& c, CodePhase phase, bool in_stage, const Block** emitting) {
  CodeWriter w(c.packed, phase, in_stage, c.index);
  *emitting = c.block;
  Emitted e;
  e.own = c.block->emit_code(phase, w);
  *emitting = nullptr;
  if (e.own) {
    e.code = w.code();
    e.preludes = w.preludes();
  } else {
    CodeWriter call(c.packed, phase, in_stage, c.index);
    e.code = "    " + call.fallback() + "\n";
  }
  return e;
}
}  // namespace

GeneratedSource generate_steps(const StepsPlan& plan, const Block** emitting) {
  GeneratedSource out;
  std::vector<std::pair<std::string, std::string>> preludes;
  std::set<std::string> keys;
  bool at_tick = false;  // which counts take() adds to
  const auto take = [&](const Emitted& e, const CodeCall& c, const char* what) {
    (at_tick ? (e.own ? out.tick_own : out.tick_interface) : (e.own ? out.between_own : out.between_interface)) += 1;
    for (const auto& p : e.preludes)
      if (keys.insert(p.first).second) preludes.push_back(p);
    return "    // block " + std::to_string(c.index) + ": '" + c.block->id() + "' (" + c.block->type() + "), " + what +
           (e.own ? "\n" : ", through its Block interface\n") + e.code;
  };
  const int nx = plan.continuous_states;
  std::ostringstream stage, major;
  for (const CodeCall& c : plan.stage_outputs) stage << take(emit(c, CodePhase::Output, true, emitting), c, "output");
  for (const CodeCall& c : plan.derivatives) stage << take(emit(c, CodePhase::Derivatives, true, emitting), c, "derivatives");
  for (const CodeCall& c : plan.between_outputs) {
    major << take(emit(c, CodePhase::Output, false, emitting), c, "output");
    if (c.outputs_end > c.outputs_begin)
      major << "    if (blockflow::compiled::any_nonfinite(s + " << c.outputs_begin << ", " << (c.outputs_end - c.outputs_begin)
            << ")) { env->failed_block = " << c.index << "; env->failed_t = t; return blockflow::compiled::kNonfiniteOutput; }\n";
  }
  for (const CodeCall& c : plan.between_updates) major << take(emit(c, CodePhase::Update, false, emitting), c, "update");
  for (int r : plan.between_recorders) major << "    env->record(env, " << r << ", t);\n";
  // An observer, or the progress callback, may have written the Context's state
  // (Simulator::mutable_context): the steps go on from it, as the interpreted loop's do.
  const char* reload = "for (long i = 0; i < bf_nx; ++i) bf_x[i] = bf_xs[i];";
  if (!plan.between_recorders.empty()) major << "    " << reload << "\n";
  major << "    ++env->major_steps;\n"
        << "    if ((env->major_steps & 4095) == 0) { env->progress(env, t); " << reload << " }  // every 4096\n"
        << "    if (env->stop->load(std::memory_order_relaxed)) return blockflow::compiled::kStopped;\n";
  // The major step at which every rate hits: every non-constant block's output, one check over
  // all of them, the updates, the recorders (the interpreted loop's order).
  std::ostringstream tick;
  at_tick = true;
  for (const CodeCall& c : plan.tick_outputs) tick << take(emit(c, CodePhase::Output, false, emitting), c, "output");
  tick << "  {\n    bool bf_bad = false;\n";
  for (const auto& [begin, end] : plan.tick_ranges)
    tick << "    bf_bad |= blockflow::compiled::any_nonfinite_wide(s + " << begin << ", " << (end - begin) << ");\n";
  tick << "    if (bf_bad) { env->failed_block = -1; env->failed_t = t; return blockflow::compiled::kNonfiniteOutput; }\n  }\n";
  for (const CodeCall& c : plan.tick_updates) tick << take(emit(c, CodePhase::Update, false, emitting), c, "update");
  for (int r : plan.tick_recorders) tick << "    env->record(env, " << r << ", t);\n";

  // The generated function's own names start with bf_; a block's code uses those of its
  // CodeWriter: s, x, xdot, xd, w, t and env.
  std::ostringstream src;
  src << "// Generated by blockflow (compiled mode): the solver's steps between hits of one diagram, and\n"
      << "// the major step at which every rate hits.\n"
      << "// The engine's runtime header, then the blocks' own code.\n"
      << kCompiledRuntimeText << "\n";
  for (const auto& p : preludes) src << "// ---- " << p.first << "\n" << p.second << "\n";
  src << "namespace {\n"
      << "using blockflow::compiled::Env;\n"
      << "constexpr long bf_nx = " << nx << ";  // continuous states\n"
      << "// A block called through its Block interface at a stage, on copies of the stage's state and\n"
      << "// derivatives in the Env's memory (env->stages holds 5 * bf_nx values).\n"
      << "[[gnu::always_inline]] inline void bf_call_stage(Env* env, int call, int block, double t, const double* x,\n"
      << "                                                 double* xdot) {\n"
      << "  double* const cx = env->stages;\n"
      << "  double* const cxdot = env->stages + bf_nx;\n"
      << "  for (long i = 0; i < bf_nx; ++i) cx[i] = x[i];\n"
      << "  if (xdot) for (long i = 0; i < bf_nx; ++i) cxdot[i] = xdot[i];\n"
      << "  env->call(env, call, block, t, cx, xdot ? cxdot : nullptr);\n"
      << "  if (xdot) for (long i = 0; i < bf_nx; ++i) xdot[i] = cxdot[i];\n"
      << "}\n"
      << "// A solver stage at (t, x): the outputs it reads, then the derivatives.\n"
      << "// (No __restrict on s, xd and w: a block called through its interface reaches them too.)\n"
      << "[[gnu::always_inline]] inline void bf_stage(Env* env, double* s, const double* xd, double* w, double t,\n"
      << "                                            const double* __restrict x, double* __restrict xdot) {\n"
      << "  (void)env; (void)s; (void)xd; (void)w; (void)t; (void)x; (void)xdot;\n"
      << stage.str() << "}\n"
      << "}  // namespace\n\n"
      << "extern \"C\" int " << compiled::kStepsSymbol
      << "(Env* env, const blockflow::compiled::Plan* bf_plan, long long bf_begin, long long bf_end) {\n"
      << "  double* const s = env->signals;\n"
      << "  double* const bf_xs = env->x;\n"
      << "  double* const xd = env->xd;\n"
      << "  double* const w = env->work;\n"

      << "  const blockflow::compiled::Plan bf_p = *bf_plan;\n"
      << "  // The state and the stages in the function's own arrays (registers, once unrolled); the\n"
      << "  // Context's copy written after each step, for the major step and whoever reads it.\n"
      << "  double bf_x[bf_nx > 0 ? bf_nx : 1], bf_st[bf_nx > 0 ? 5 * bf_nx : 1];\n"
      << "  for (long i = 0; i < bf_nx; ++i) bf_x[i] = bf_xs[i];\n"
      << "  (void)s; (void)xd; (void)w; (void)bf_x; (void)bf_st;\n"
      << "  for (long long bf_k = bf_begin; bf_k <= bf_end; ++bf_k) {\n"
      << "    const double bf_t0 = bf_p.time(bf_k - 1);\n"
      << "    env->t = bf_t0;\n";
  if (nx > 0) {
    src << "    const auto bf_f = [&](double t, const double* x, double* xdot) { bf_stage(env, s, xd, w, t, x, xdot); };\n";
    if (plan.euler)
      src << "    blockflow::compiled::euler_step<bf_nx>(bf_f, bf_t0, bf_p.h, bf_nx, bf_x, bf_st);\n";
    else
      src << "    blockflow::compiled::rk4_step<bf_nx>(bf_f, bf_t0, bf_p.h, bf_p.half, bf_p.sixth, bf_nx, bf_x, bf_st);\n";
    src << "    for (long i = 0; i < bf_nx; ++i) bf_xs[i] = bf_x[i];\n";
  }
  src << "    if (bf_k == bf_p.n) break;  // the interval's end: the Simulator's\n"
      << "    ++env->steps;\n"
      << "    const double t = bf_p.time(bf_k);\n";
  if (nx > 0)
    src << "    if (blockflow::compiled::any_nonfinite(bf_x, bf_nx)) { env->failed_t = t; "
           "return blockflow::compiled::kNonfiniteState; }\n";
  src << "    env->t = t;\n"
      << "    // The major step between hits.\n"
      << "    const double* const x = bf_xs;\n"
      << "    double* const xdot = nullptr;\n"
      << "    (void)x; (void)xdot;\n"
      << major.str() << "  }\n"
      << "  return blockflow::compiled::kOk;\n"
      << "}\n\n"
      << "extern \"C\" int " << compiled::kTickSymbol << "(Env* env, double t) {\n"
      << "  double* const s = env->signals;\n"
      << "  const double* const x = env->x;\n"
      << "  double* const xd = env->xd;\n"
      << "  double* const w = env->work;\n"
      << "  double* const xdot = nullptr;\n"
      << "  (void)s; (void)x; (void)xd; (void)w; (void)xdot;\n"
      << tick.str()
      << "  return blockflow::compiled::kOk;\n"
      << "}\n";
  out.text = src.str();
  return out;
}

// ---- compiling and loading ----

std::vector<std::string> compiler_command() {
  const char* cxx = std::getenv("BLOCKFLOW_CXX");
  std::vector<std::string> cmd{cxx && *cxx ? cxx : BLOCKFLOW_CODEGEN_CXX};
  // The engine's own floating-point rules (no contraction into fused multiply-adds), so that
  // the generated code rounds as the blocks' methods do.
  for (const char* f : {"-std=c++20", "-O3", "-fno-tree-vectorize", "-fPIC", "-shared", "-ffp-contract=off", "-w"}) cmd.emplace_back(f);
  // More flags, after these (BLOCKFLOW_CXXFLAGS="-march=native"), split at spaces.
  if (const char* extra = std::getenv("BLOCKFLOW_CXXFLAGS")) {
    std::istringstream words(extra);
    for (std::string w; words >> w;) cmd.push_back(w);
  }
  return cmd;
}

namespace {
std::string first_lines(const std::filesystem::path& file, int n) {
  std::ifstream in(file);
  std::string line, text;
  for (int i = 0; i < n && std::getline(in, line); ++i) text += "\n    " + line;
  return text;
}

struct TempDir {
  std::filesystem::path path;
  ~TempDir() {
    std::error_code ec;
    if (!path.empty()) std::filesystem::remove_all(path, ec);
  }
};
}  // namespace

CompiledCode::~CompiledCode() {
  if (handle_) dlclose(handle_);
}

std::shared_ptr<const CompiledCode> CompiledCode::get(const std::string& source) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const CompiledCode>> loaded;
  std::lock_guard<std::mutex> lock(mutex);
  if (auto it = loaded.find(source); it != loaded.end()) return it->second;

  const auto fail = [](const std::string& why) {
    return RunError("run.compile", "compiled mode: " + why + "; nothing was run (set \"compiled\": false to run interpreted)");
  };
  const char* tmp = std::getenv("TMPDIR");
  std::string pattern = std::string(tmp && *tmp ? tmp : "/tmp") + "/blockflow-compiled-XXXXXX";
  TempDir dir;
  if (!mkdtemp(pattern.data())) throw fail("cannot make a folder for the generated code in " + pattern + ": " + std::strerror(errno));
  dir.path = pattern;
  const auto cpp = dir.path / "steps.cpp", so = dir.path / "steps.so", log = dir.path / "compiler.log";
  {
    std::ofstream f(cpp);
    f << source;
    if (!f.flush()) throw fail("cannot write " + cpp.string());
  }
  // For reading what was compiled: BLOCKFLOW_COMPILED_SOURCE=<file> keeps a copy of the source.
  if (const char* keep = std::getenv("BLOCKFLOW_COMPILED_SOURCE"); keep && *keep) {
    std::ofstream f(keep);
    f << source;
    if (!f.flush()) throw fail(std::string("cannot write BLOCKFLOW_COMPILED_SOURCE=") + keep);
  }
  std::vector<std::string> cmd = compiler_command();
  cmd.insert(cmd.end(), {"-o", so.string(), cpp.string()});
  std::vector<char*> argv;
  for (auto& a : cmd) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0)
    throw fail("cannot run the C++ compiler '" + cmd[0] + "': " + std::strerror(spawned) +
               " (install g++, or name a compiler in BLOCKFLOW_CXX)");
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) throw fail(std::string("waiting for the compiler failed: ") + std::strerror(errno));
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw fail("the C++ compiler '" + cmd[0] + "' failed on the generated code (" +
               (WIFEXITED(status) ? "exit status " + std::to_string(WEXITSTATUS(status)) : std::string("killed by a signal")) +
               "):" + first_lines(log, 12));
  void* handle = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) throw fail(std::string("cannot load the compiled code: ") + dlerror());
  std::shared_ptr<CompiledCode> code(new CompiledCode);
  code->handle_ = handle;
  code->steps_ = reinterpret_cast<compiled::StepsFn>(dlsym(handle, compiled::kStepsSymbol));
  code->tick_ = reinterpret_cast<compiled::TickFn>(dlsym(handle, compiled::kTickSymbol));
  if (!code->steps_ || !code->tick_) throw fail("the compiled code lacks its entry points");
  loaded.emplace(source, code);
  return code;
}

}  // namespace detail
}  // namespace blockflow
