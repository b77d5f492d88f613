#include "sources/sine.h"

#include "blockflow/codegen.h"

#include <cmath>

#include "builtin_blocks.h"

namespace blockflow::blocks {

Sine::Sine(const Params& params)
    : amplitude_(params.number("amplitude")),
      frequency_(params.number("frequency")),
      phase_(params.number("phase")),
      bias_(params.number("bias")) {
  add_output("y", 1);
  set_sample_time(params.has("period") ? SampleTime::discrete(params.number("period"))
                                       : SampleTime::continuous());
}

void Sine::output(const BlockContext& ctx) const {
  ctx.out_scalar(0) = bias_ + amplitude_ * std::sin(frequency_ * ctx.time() + phase_);
}

bool Sine::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase != CodePhase::Output) return false;
  w.line(w.out(0) + " = " + CodeWriter::number(bias_) + " + " + CodeWriter::number(amplitude_) + " * std::sin(" +
         CodeWriter::number(frequency_) + " * " + w.t() + " + " + CodeWriter::number(phase_) + ");");
  return true;
}

void register_sine(Registry& registry) {
  BlockTypeInfo info;
  info.type = "sine";
  info.category = "sources";
  info.doc =
      "A sine wave: y = bias + amplitude sin(frequency t + phase), frequency in rad/s, phase "
      "in rad. Continuous; when `period` (s) is given it is sampled at t = n period and held "
      "in between.";
  info.outputs = {{"y", "1", "the sine"}};
  info.params = {param("amplitude", ParamType::Number).def(1).doc("peak value, in the units of y"),
                 param("frequency", ParamType::Number).def(1).unit("rad/s").doc("angular frequency"),
                 param("phase", ParamType::Number).def(0).unit("rad").doc("phase at t = 0"),
                 param("bias", ParamType::Number).def(0).doc("offset added to the wave"),
                 param("period", ParamType::Number)
                     .optional()
                     .positive()
                     .unit("s")
                     .doc("sample period; absent: continuous")};
  info.factory = make_factory<Sine>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
