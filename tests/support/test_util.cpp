#include "support/test_util.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdio>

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

int run_cli(const std::string& args, std::string* output) {
  const std::string cmd = std::string(BLOCKFLOW_CLI) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> buf;
  std::string out;
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  int status = pclose(p);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace blockflow::testing
