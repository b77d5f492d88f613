// libFuzzer target: any bytes through the loader and the builder. Every input must end in a
// DiagramError (or be a valid diagram); any other exception, crash, leak, or undefined
// behaviour is a bug. Run by tools/fuzz.
#include <cstddef>
#include <cstdint>
#include <string>

#include "blockflow/diagram_builder.h"
#include "blockflow/errors.h"
#include "blockflow/registry.h"
#include "blockflow/simulator.h"

namespace {
const blockflow::Registry& registry() {
  static const blockflow::Registry* r = [] {
    auto* reg = new blockflow::Registry();
    blockflow::register_builtin_blocks(*reg);
    return reg;
  }();
  return *r;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  blockflow::LoadOptions options;
  options.defer_errors = true;
  try {
    blockflow::DiagramSpec spec = blockflow::parse_diagram(text, "fuzz.json", options);
    auto diagram = blockflow::build_diagram(spec, registry());
    // Compiled mode's checks (its solver) stay; its compiler run does not: it is not the
    // loader's and builder's code this fuzzes, and a compile per input would be seconds.
    if (spec.simulation.compiled && spec.simulation.solver != "dopri45") spec.simulation.compiled = false;
    blockflow::Simulator simulator(*diagram, spec.simulation);  // checks the settings too
    (void)simulator;
  } catch (const blockflow::DiagramError&) {
    // the expected way to refuse an input
  }
  return 0;
}
