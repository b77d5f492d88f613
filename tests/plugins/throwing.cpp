// "testthrow" registers one type, then refuses to go on (as a plugin that cannot find a
// licence or a data file would). Nothing of it may stay registered.
#include <blockflow/plugin_api.h>

#include <stdexcept>
#include <utility>

namespace {
class Zero final : public blockflow::Block {
 public:
  explicit Zero(const blockflow::Params&) { add_output("y", 1); }
  void output(const blockflow::BlockContext& c) const override { c.out_scalar(0) = 0.0; }
};

void register_blocks(blockflow::Registry& registry) {
  blockflow::BlockTypeInfo info;
  info.type = "testthrow_zero";
  info.category = "test";
  info.doc = "y = 0.";
  info.factory = blockflow::make_factory<Zero>();
  registry.add(std::move(info));
  throw std::runtime_error("calibration table /nonexistent/table.csv cannot be read");
}
}  // namespace

BLOCKFLOW_PLUGIN("testthrow", "1.0", register_blocks)
