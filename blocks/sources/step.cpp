#include "sources/step.h"

#include "blockflow/codegen.h"

#include <limits>

#include "builtin_blocks.h"

namespace blockflow::blocks {

Step::Step(const Params& params)
    : time_(params.number("time")), before_(params.number("before")), after_(params.number("after")) {
  add_output("y", 1);
  set_sample_time(SampleTime::fixed_in_minor_step());
}

void Step::output(const BlockContext& ctx) const {
  ctx.out_scalar(0) = ctx.time() < time_ ? before_ : after_;
}

double Step::next_time_event(double t) const {
  return t < time_ ? time_ : std::numeric_limits<double>::infinity();
}

bool Step::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase != CodePhase::Output) return false;
  w.line(w.out(0) + " = " + w.t() + " < " + CodeWriter::number(time_) + " ? " + CodeWriter::number(before_) + " : " +
         CodeWriter::number(after_) + ";");
  return true;
}

void register_step(Registry& registry) {
  BlockTypeInfo info;
  info.type = "step";
  info.category = "sources";
  info.doc =
      "A single step: y = before for t < time (s), y = after for t >= time. The simulator "
      "lands a major step exactly at `time`, so solvers never integrate across the switch.";
  info.outputs = {{"y", "1", "before, then after"}};
  info.params = {param("time", ParamType::Number).def(1).unit("s").doc("switching time"),
                 param("before", ParamType::Number).def(0).doc("output before the switch"),
                 param("after", ParamType::Number).def(1).doc("output from the switch on")};
  info.factory = make_factory<Step>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
