#include "support/test_util.h"

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "blockflow/diagram_builder.h"

namespace blockflow::testing {

namespace {
LoadOptions deferred() {
  LoadOptions o;
  o.defer_errors = true;
  return o;
}
}  // namespace

const Registry& builtin_registry() {
  static const Registry* registry = [] {
    auto* r = new Registry();
    register_builtin_blocks(*r);
    return r;
  }();
  return *registry;
}

std::unique_ptr<Diagram> build_json(const std::string& json_text) {
  DiagramSpec spec = parse_diagram(json_text, "test.json", deferred());
  return build_diagram(spec, builtin_registry());
}

RunResult run_json(const std::string& json_text) {
  DiagramSpec spec = parse_diagram(json_text, "test.json", deferred());
  RunResult r;
  r.diagram = build_diagram(spec, builtin_registry());
  Simulator sim(*r.diagram, spec.simulation);
  sim.add_observer(&r.recorder);
  sim.run();
  r.steps = sim.steps();
  r.final_context = sim.context();
  return r;
}

std::vector<Diagnostic> rejection(const std::string& json_text) {
  try {
    DiagramSpec spec = parse_diagram(json_text, "test.json", deferred());
    auto d = build_diagram(spec, builtin_registry());
    Simulator sim(*d, spec.simulation);
  } catch (const DiagramError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << "the diagram was accepted but should have been rejected:\n" << json_text;
  return {};
}

double decimal(long long n, int digits) { return std::strtod((std::to_string(n) + "e-" + std::to_string(digits)).c_str(), nullptr); }

int run_shell(const std::string& command, std::string* output) {
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> buf;
  std::string out;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  const int status = pclose(p);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

int run_cli(const std::string& args, std::string* output) { return run_shell(std::string(BLOCKFLOW_CLI) + " " + args, output); }

void TempFolderTest::SetUp() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  dir_ = std::filesystem::temp_directory_path() /
         ("blockflow_" + std::string(info->test_suite_name()) + "_" + std::string(info->name()));
  std::filesystem::remove_all(dir_);
  std::filesystem::create_directories(dir_);
}

void TempFolderTest::TearDown() { std::filesystem::remove_all(dir_); }

std::string TempFolderTest::write(const std::string& name, const std::string& text) {
  const std::filesystem::path p = dir_ / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p.string();
}

std::string TempFolderTest::slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

const char* const kGainMse = R"({
  "blockflow": 1, "name": "gain_mse",
  "parameters": { "k": 1 },
  "simulation": { "t_end": 0.1 },
  "blocks": [
    { "id": "r", "type": "constant", "params": { "value": 1 } },
    { "id": "g", "type": "gain", "params": { "k": "$k" } },
    { "id": "err", "type": "mse", "params": { "period": 0.01 } }
  ],
  "connections": [ { "from": "r.y", "to": "g.u" }, { "from": "r.y", "to": "err.reference" },
                   { "from": "g.y", "to": "err.output" } ]
})";

const char* const kInfiniteAtHalf = R"({"blockflow": 1, "name": "infinite_at_half",
  "simulation": {"t_end": 1.0},
  "blocks": [{"id": "t", "type": "clock"}, {"id": "half", "type": "constant", "params": {"value": 0.5}},
             {"id": "shift", "type": "sum", "params": {"signs": "+-"}},
             {"id": "hold", "type": "zero_order_hold", "params": {"period": 0.1}},
             {"id": "inv", "type": "product", "params": {"ops": "/"}},
             {"id": "log", "type": "scope", "params": {"period": 0.1}}],
  "connections": [{"from": "t.y", "to": "shift.u1"}, {"from": "half.y", "to": "shift.u2"},
                  {"from": "shift.y", "to": "hold.u"}, {"from": "hold.y", "to": "inv.u1"}, {"from": "inv.y", "to": "log.u1"}]})";

}  // namespace blockflow::testing
