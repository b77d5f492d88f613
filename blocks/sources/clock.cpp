#include "sources/clock.h"

#include "blockflow/codegen.h"

#include <utility>

#include "builtin_blocks.h"

namespace blockflow::blocks {

Clock::Clock(const Params& /*params*/) {
  add_output("y", 1);
  set_sample_time(SampleTime::continuous());
}

void Clock::output(const BlockContext& ctx) const { ctx.out_scalar(0) = ctx.time(); }

bool Clock::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase != CodePhase::Output) return false;
  w.line(w.out(0) + " = " + w.t() + ";");
  return true;
}

void register_clock(Registry& registry) {
  BlockTypeInfo info;
  info.type = "clock";
  info.category = "sources";
  info.doc = "Outputs the simulation time: y = t (s). Continuous, so solver stages see their own t.";
  info.outputs = {{"y", "1", "time (s)"}};
  info.factory = make_factory<Clock>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
