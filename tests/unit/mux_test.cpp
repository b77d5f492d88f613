#include <gtest/gtest.h>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

TEST(Mux, StacksInputsInPortOrder) {
  // Connections listed u3 first: the order of y follows the port numbers, not the file.
  auto r = run_json(diagram(R"([
      {"id": "a", "type": "constant", "params": {"value": 1}},
      {"id": "b", "type": "constant", "params": {"value": [2, 3]}},
      {"id": "c", "type": "constant", "params": {"value": 4}},
      {"id": "m", "type": "mux"},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                            R"([{"from": "c.y", "to": "m.u3"}, {"from": "a.y", "to": "m.u1"},
                                {"from": "b.y", "to": "m.u2"}, {"from": "m.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns, (std::vector<std::string>{"m.y[0]", "m.y[1]", "m.y[2]", "m.y[3]"}));
  EXPECT_EQ(tr.rows[0], (std::vector<double>{1.0, 2.0, 3.0, 4.0}));
}

TEST(Mux, CarriesTimeVaryingSignals) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "g", "type": "gain", "params": {"k": -2}},
      {"id": "m", "type": "mux", "params": {"inputs": 2}},
      {"id": "log", "type": "scope", "params": {"period": 0.25}}])",
                            R"([{"from": "clk.y", "to": "m.u1"}, {"from": "clk.y", "to": "g.u"},
                                {"from": "g.y", "to": "m.u2"}, {"from": "m.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.t.size(), 4u);
  for (std::size_t k = 0; k < tr.t.size(); ++k) {
    EXPECT_EQ(tr.rows[k][0], tr.t[k]);
    EXPECT_EQ(tr.rows[k][1], -2.0 * tr.t[k]);
  }
}

// "inputs": 3 declares u3 even though the file does not connect it.
TEST(Mux, InputsParameterDeclaresThePorts) {
  const std::string message =
      expect_rejected(diagram(R"([
      {"id": "a", "type": "constant"},
      {"id": "m", "type": "mux", "params": {"inputs": 3}},
      {"id": "log", "type": "scope"}])",
                              R"([{"from": "a.y", "to": "m.u1"}, {"from": "a.y", "to": "m.u2"},
                                                          {"from": "m.y", "to": "log.u1"}])"),
                      "connect.unconnected", "/blocks/1");
  EXPECT_NE(message.find("u3"), std::string::npos) << message;
}

}  // namespace
