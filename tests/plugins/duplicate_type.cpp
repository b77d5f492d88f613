// "testdup" registers a type named "gain", which the built-in blocks already have.
#include <blockflow/plugin_api.h>

#include <utility>

namespace {
class Doubler final : public blockflow::Block {
 public:
  explicit Doubler(const blockflow::Params&) { add_input("u"); add_output("y"); }
  void output(const blockflow::BlockContext& c) const override { c.out(0) = 2.0 * c.in(0); }
};

void register_blocks(blockflow::Registry& registry) {
  blockflow::BlockTypeInfo ok;  // registered first: it must not stay when the plugin is refused
  ok.type = "testdup_doubler";
  ok.category = "test";
  ok.doc = "y = 2 u.";
  ok.factory = blockflow::make_factory<Doubler>();
  registry.add(std::move(ok));
  blockflow::BlockTypeInfo clash;
  clash.type = "gain";
  clash.category = "test";
  clash.doc = "y = 2 u.";
  clash.factory = blockflow::make_factory<Doubler>();
  registry.add(std::move(clash));
}
}  // namespace

BLOCKFLOW_PLUGIN("testdup", "1.0", register_blocks)
