#include <gtest/gtest.h>

#include "unit/block_test_util.h"

namespace {

using blockflow::testing::diagram;
using blockflow::testing::expect_rejected;
using blockflow::testing::run_json;

std::string saturate(const std::string& params, const char* value) {
  return diagram(R"([
      {"id": "c", "type": "constant", "params": {"value": )" +
                     std::string(value) + R"(}},
      {"id": "s", "type": "saturation", "params": )" +
                     params + R"(},
      {"id": "log", "type": "scope", "params": {"period": 0.5}}])",
                 R"([{"from": "c.y", "to": "s.u"}, {"from": "s.y", "to": "log.u1"}])");
}

TEST(Saturation, ClipsEachElementToItsLimits) {
  auto r = run_json(saturate(R"({"lower": -1, "upper": 2})", "[-5, -1, 0.5, 2, 5]"));
  EXPECT_EQ(r.recorder.trace("log").rows[0], (std::vector<double>{-1.0, -1.0, 0.5, 2.0, 2.0}));
}

TEST(Saturation, DefaultsToMinusOneAndOne) {
  auto r = run_json(saturate("{}", "[-3, 0.25, 3]"));
  EXPECT_EQ(r.recorder.trace("log").rows[0], (std::vector<double>{-1.0, 0.25, 1.0}));
}

TEST(Saturation, EqualLimitsGiveAConstant) {
  auto r = run_json(saturate(R"({"lower": 0.5, "upper": 0.5})", "[-7, 7]"));
  EXPECT_EQ(r.recorder.trace("log").rows[0], (std::vector<double>{0.5, 0.5}));
}

// A ramp t through [-0.25, 0.5]: y = t up to 0.5 s, then 0.5.
TEST(Saturation, ClipsARamp) {
  auto r = run_json(diagram(R"([
      {"id": "clk", "type": "clock"},
      {"id": "s", "type": "saturation", "params": {"lower": -0.25, "upper": 0.5}},
      {"id": "log", "type": "scope", "params": {"period": 0.1}}])",
                            R"([{"from": "clk.y", "to": "s.u"}, {"from": "s.y", "to": "log.u1"}])"));
  const auto& tr = r.recorder.trace("log");
  const auto y = tr.column("s.y");
  ASSERT_EQ(y.size(), 10u);
  for (std::size_t k = 0; k < y.size(); ++k) EXPECT_EQ(y[k], k <= 5 ? tr.t[k] : 0.5) << "t = " << tr.t[k];
}

TEST(Saturation, RejectsLowerAboveUpper) {
  const std::string message =
      expect_rejected(saturate(R"({"lower": 2, "upper": 1})", "0"), "param.value", "/blocks/1/params/upper");
  EXPECT_NE(message.find('2'), std::string::npos) << message;
  EXPECT_NE(message.find('1'), std::string::npos) << message;
}

}  // namespace
