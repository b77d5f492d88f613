// What a block's factory is told about its connections (BlockConfig): the connected inputs and
// outputs, so that a block may size itself by the first and skip computing an unread output.
#include <gtest/gtest.h>

#include "blockflow/diagram_builder.h"
#include "blockflow/diagram_spec.h"
#include "support/test_util.h"

namespace blockflow::testing {
namespace {

std::vector<BlockConfig> seen;  // every config the probe's factory received

class Probe : public Block {
 public:
  explicit Probe(const BlockConfig& c) {
    seen.push_back(c);
    add_input("u", 1);
    add_output("a", 1);
    add_output("b", 1);
    add_output("c", 1);
  }
  void output(const BlockContext& ctx) const override {
    ctx.out(0)[0] = ctx.in_scalar(0);
    ctx.out(1)[0] = ctx.in_scalar(0);
    ctx.out(2)[0] = ctx.in_scalar(0);
  }
};

TEST(BlockConfig, SaysWhichOutputsTheDiagramConnects) {
  Registry registry;
  register_builtin_blocks(registry);
  BlockTypeInfo info;
  info.type = "probe";
  info.factory = make_factory<Probe>();
  registry.add(info);
  seen.clear();
  // p's output b feeds two blocks and c one; a is unread. q feeds nothing.
  const DiagramSpec spec = parse_diagram(R"({"blockflow": 1, "simulation": {"t_end": 1},
    "blocks": [{"id": "k", "type": "constant", "params": {"value": 1}}, {"id": "p", "type": "probe"},
               {"id": "q", "type": "probe"}, {"id": "s", "type": "scope"}],
    "connections": [{"from": "k.y", "to": "p.u"}, {"from": "p.b", "to": "q.u"}, {"from": "p.c", "to": "s.u1"},
                    {"from": "p.b", "to": "s.u2"}]})",
                                         "probe.json");
  const auto diagram = build_diagram(spec, registry);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0].id, "p");
  EXPECT_EQ(seen[0].connected_outputs, (std::vector<std::string>{"b", "c"}));
  EXPECT_FALSE(seen[0].output_connected("a"));
  EXPECT_TRUE(seen[0].output_connected("b"));
  EXPECT_TRUE(seen[0].output_connected("c"));
  EXPECT_EQ(seen[0].connected_inputs, std::vector<std::string>{"u"});
  EXPECT_EQ(seen[1].id, "q");
  EXPECT_TRUE(seen[1].connected_outputs.empty());
  EXPECT_FALSE(seen[1].output_connected("a"));
}

// A connection that names only the block means its only output: every port counts as read.
TEST(BlockConfig, AConnectionWithoutAPortCountsForEveryOutput) {
  BlockConfig c;
  c.outputs_known = true;
  c.connected_outputs = {""};
  EXPECT_TRUE(c.output_connected("a"));
  EXPECT_TRUE(c.output_connected("anything"));
}

// A config made by hand (not by build_diagram) says nothing about the connections: a block must
// then compute every output.
TEST(BlockConfig, UnknownConnectionsCountAsConnected) {
  BlockConfig c;
  EXPECT_TRUE(c.output_connected("g"));
  c.outputs_known = true;
  EXPECT_FALSE(c.output_connected("g"));
}

}  // namespace
}  // namespace blockflow::testing

namespace blockflow {
namespace {

// The numbered inputs u1 ... un, as hand-counted: no u0, no leading zero, no capital, at most
// 7 digits (u1234567 is input 1 234 567; u12345678 no input number).
TEST(InputNumber, ReadsOnlyWellFormedNumberedInputs) {
  EXPECT_EQ(input_number("u1"), 1);
  EXPECT_EQ(input_number("u12"), 12);
  EXPECT_EQ(input_number("u1234567"), 1234567);
  for (const char* bad : {"", "u", "u0", "u01", "U1", "x1", "u1a", "u-1", "u12345678"}) EXPECT_EQ(input_number(bad), 0) << bad;
}

}  // namespace
}  // namespace blockflow
