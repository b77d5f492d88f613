#include "sources/constant.h"

#include <utility>

#include "block_util.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

Constant::Constant(const Params& params) : value_(params.vector("value")) {
  add_output("y", static_cast<int>(value_.size()));
  set_sample_time(SampleTime::constant());
}

void Constant::output(const BlockContext& ctx) const { ctx.out(0) = value_; }

void register_constant(Registry& registry) {
  BlockTypeInfo info;
  info.type = "constant";
  info.category = "sources";
  info.doc =
      "Outputs a fixed value: y = value. A vector value gives a vector signal of the same "
      "length. Computed once before t = 0; the value carries the units of whatever it feeds.";
  info.outputs = {{"y", "length of value", "the value"}};
  info.params = {param("value", ParamType::Vector).def(1).doc("the output value (a number or an array)")};
  info.factory = make_factory<Constant>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
