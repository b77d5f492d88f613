// A working plugin, "testgood": test_offset, y = u + offset. Loaded next to broken ones to
// show that one bad library does not stop the others.
#include <blockflow/plugin_api.h>

#include <utility>

namespace testgood {

class Offset final : public blockflow::Block {
 public:
  explicit Offset(const blockflow::Params& p) : offset_(p.number("offset")) {
    add_input("u");
    add_output("y");
  }
  void output(const blockflow::BlockContext& c) const override { c.out(0) = c.in(0).array() + offset_; }

 private:
  double offset_;
};

void register_blocks(blockflow::Registry& registry) {
  blockflow::BlockTypeInfo info;
  info.type = TESTGOOD_TYPE;  // the same source also builds "testother", which clashes with it
  info.category = "test";
  info.doc = "Adds a constant: y = u + offset.";
  info.inputs = {{"u", "n", "signal"}};
  info.outputs = {{"y", "n", "u + offset"}};
  info.params = {blockflow::param("offset", blockflow::ParamType::Number).def(0).doc("added to every element")};
  info.factory = blockflow::make_factory<Offset>();
  registry.add(std::move(info));
}

}  // namespace testgood

BLOCKFLOW_PLUGIN(TESTGOOD_NAME, "2.5.1", testgood::register_blocks)
