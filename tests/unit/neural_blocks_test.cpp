// The paper's neural blocks one at a time, against values computed by hand from their laws
// (blocks/neural/*.h), and their refusals of bad parameters and widths.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "unit/block_test_util.h"

namespace blockflow::testing {
namespace {

const char* kSim = R"({"t_end": 0.05, "solver": "rk4", "max_step": 0.01})";

// The weights vector of the scope "log" at its first row.
std::vector<double> first_row(const std::string& text) {
  auto r = run_json(text);
  return r.recorder.trace("log").rows.at(0);
}

std::string fuzz(double v, const std::string& params) {
  return diagram(R"([{"id": "v", "type": "constant", "params": {"value": )" + std::to_string(v) +
                     R"(}}, {"id": "f", "type": "fuzzifier", "params": )" + params +
                     R"(}, {"id": "log", "type": "scope", "params": {"period": 0.01}}])",
                 R"([{"from": "v.y", "to": "f.v"}, {"from": "f.w", "to": "log.u1"}])", kSim);
}

TEST(Fuzzifier, CrispDefaultIsThePapersSignRule) {
  EXPECT_EQ(first_row(fuzz(0.0, "{}")), (std::vector<double>{1.0, 0.0}));  // y >= 0: model 1
  EXPECT_EQ(first_row(fuzz(3.0, "{}")), (std::vector<double>{1.0, 0.0}));
  EXPECT_EQ(first_row(fuzz(-0.001, "{}")), (std::vector<double>{0.0, 1.0}));
  EXPECT_EQ(first_row(fuzz(-0.4, R"({"centers": [2, 0, -1]})")), (std::vector<double>{0.0, 1.0, 0.0}));
}

TEST(Fuzzifier, TriangularIsAPartitionOfUnity) {
  const std::string p = R"({"membership": "triangular", "centers": [-1, 2, 0]})";
  // between 0 and 2 at v = 1.5: w(0) = (2 - 1.5)/2 = 0.25, w(2) = 0.75
  EXPECT_EQ(first_row(fuzz(1.5, p)), (std::vector<double>{0.0, 0.75, 0.25}));
  EXPECT_EQ(first_row(fuzz(-0.25, p)), (std::vector<double>{0.25, 0.0, 0.75}));
  EXPECT_EQ(first_row(fuzz(-7.0, p)), (std::vector<double>{1.0, 0.0, 0.0}));
  EXPECT_EQ(first_row(fuzz(9.0, p)), (std::vector<double>{0.0, 1.0, 0.0}));
}

TEST(Fuzzifier, GaussianIsNormalised) {
  const auto w = first_row(fuzz(0.5, R"({"membership": "gaussian", "centers": [1, -1], "sigma": 2})"));
  const double a = std::exp(-0.5 * 0.0625), b = std::exp(-0.5 * 0.5625);
  EXPECT_NEAR(w[0], a / (a + b), 1e-15);
  EXPECT_NEAR(w[1], b / (a + b), 1e-15);
}

// Crisp: the nearest center, also for a v whose distances to the centers overflow (1e308 −
// (−1e308) is infinite; −9e307 is the nearer).
TEST(Fuzzifier, TheNearestCenterOfAFarAwayInputIsFound) {
  EXPECT_EQ(first_row(fuzz(1e308, R"({"centers": [-1e308, -9e307]})")), (std::vector<double>{0.0, 1.0}));
}

TEST(Fuzzifier, RejectsRepeatedCentersAndUnknownShapes) {
  EXPECT_NE(expect_rejected(fuzz(0, R"({"centers": [1, 1]})"), "param.value", "/params/centers").find("distinct"),
            std::string::npos);
  expect_rejected(fuzz(0, R"({"membership": "bell"})"), "param.type", "/params/membership");
  // ±1.7e308 are finite, but 1.7e308 - (-1.7e308) is not: v = 0 would weigh them 0 and 1, not 1/2 each.
  EXPECT_NE(expect_rejected(fuzz(0, R"({"membership": "triangular", "centers": [-1.7e308, 1.7e308]})"), "param.value",
                            "/params/centers")
                .find("expected centers less than 1.8e308 apart"),
            std::string::npos);
}

std::string consts(const std::string& extra_blocks, const std::string& conns) {
  return diagram(R"([{"id": "w", "type": "constant", "params": {"value": [0.25, 0.75]}},
                     {"id": "a", "type": "constant", "params": {"value": [1, 2]}},
                     {"id": "b", "type": "constant", "params": {"value": [3, 4]}},
                     {"id": "log", "type": "scope", "params": {"period": 0.01}})" +
                     extra_blocks + "]",
                 conns, kSim);
}

TEST(WeightedSum, IsTheWeightedSumOfItsInputs) {
  const auto y = first_row(consts(R"(, {"id": "s", "type": "weighted_sum"})",
                                  R"([{"from": "w.y", "to": "s.w"}, {"from": "a.y", "to": "s.u1"},
                                      {"from": "b.y", "to": "s.u2"}, {"from": "s.y", "to": "log.u1"}])"));
  EXPECT_EQ(y, (std::vector<double>{0.25 * 1 + 0.75 * 3, 0.25 * 2 + 0.75 * 4}));
}

TEST(WeightedSum, RejectsUnequalWidthsAndAWrongNumberOfWeights) {
  const std::string bad = consts(R"(, {"id": "one", "type": "constant", "params": {"value": 1}},
                                     {"id": "s", "type": "weighted_sum"})",
                                 R"([{"from": "w.y", "to": "s.w"}, {"from": "a.y", "to": "s.u1"},
                                     {"from": "one.y", "to": "s.u2"}, {"from": "s.y", "to": "log.u1"}])");
  EXPECT_NE(rejection(bad).size(), 0u);
  const std::string three = consts(R"(, {"id": "s", "type": "weighted_sum", "params": {"inputs": 3}})",
                                   R"([{"from": "w.y", "to": "s.w"}, {"from": "a.y", "to": "s.u1"},
                                       {"from": "b.y", "to": "s.u2"}, {"from": "b.y", "to": "s.u3"},
                                       {"from": "s.y", "to": "log.u1"}])");
  EXPECT_NE(rejection(three).size(), 0u);  // w has 2 weights, 3 inputs
}

std::string law(double g, const std::string& params) {
  return diagram(R"([{"id": "rn", "type": "constant", "params": {"value": 0.5}},
                     {"id": "r", "type": "constant", "params": {"value": 0.4}},
                     {"id": "y", "type": "constant", "params": {"value": 0.3}},
                     {"id": "g", "type": "constant", "params": {"value": )" +
                     std::to_string(g) + R"(}},
                     {"id": "vf", "type": "constant", "params": {"value": 0.1}},
                     {"id": "c", "type": "indirect_control", "params": )" +
                     params + R"(},
                     {"id": "log", "type": "scope", "params": {"period": 0.01}}])",
                 R"([{"from": "rn.y", "to": "c.r_next"}, {"from": "r.y", "to": "c.r"}, {"from": "y.y", "to": "c.y"},
                     {"from": "g.y", "to": "c.g"}, {"from": "vf.y", "to": "c.vf"},
                     {"from": "c.u", "to": "log.u1"}, {"from": "c.g", "to": "log.u2"}])",
                 kSim);
}

// y* = 0.5 - 0.5 (0.4 - 0.3) = 0.45
TEST(IndirectControl, InvertsTheOneStepPrediction) {
  auto v = first_row(law(0.2, "{}"));
  EXPECT_NEAR(v[0], (std::atanh(0.45) - 0.1) / 0.2, 1e-14);
  EXPECT_EQ(v[1], 0.2);
  v = first_row(law(0.2, R"({"law": "linear"})"));
  EXPECT_NEAR(v[0], (0.45 - 0.1) / 0.2, 1e-14);
  v = first_row(law(0.2, R"({"gamma": -0.5})"));  // the paper's printed sign: y* = 0.5 + 0.05
  EXPECT_NEAR(v[0], (std::atanh(0.55) - 0.1) / 0.2, 1e-14);
}

TEST(IndirectControl, GuardsTheGainAndClipsTheTarget) {
  EXPECT_EQ(first_row(law(0.001, "{}"))[1], 0.01);
  EXPECT_EQ(first_row(law(-0.001, "{}"))[1], -0.01);
  EXPECT_EQ(first_row(law(0.0, "{}"))[1], 0.01);  // sgn(0) = +1
  const auto v = first_row(law(0.2, R"({"y_clip": 0.3})"));
  EXPECT_NEAR(v[0], (std::atanh(0.3) - 0.1) / 0.2, 1e-14);
}

// A weights file for a (1, 2, 1) network.
std::string weights_file(const std::string& json) {
  const auto p = std::filesystem::temp_directory_path() / ("blockflow_w_" + std::to_string(::getpid()) + ".json");
  std::ofstream(p) << json;
  return p.string();
}

const char* kNet = R"({"J": [0.5, -0.25], "B": [[0.2], [0.4]], "C": [[0.3, -0.6]]})";

std::string identifier(const std::string& file, double target, double learn, const std::string& extra = "") {
  return diagram(R"([{"id": "u", "type": "constant", "params": {"value": 0.7}},
                     {"id": "t", "type": "constant", "params": {"value": )" +
                     std::to_string(target) + R"(}},
                     {"id": "w", "type": "constant", "params": {"value": )" +
                     std::to_string(learn) + R"(}},
                     {"id": "id", "type": "rtnn_identifier", "params": {"N": 2, "eta": 0.1, "alpha": 0.5,
                      "initial_weights": ")" +
                     file + "#/net\"" + extra + R"(}},
                     {"id": "log", "type": "scope", "params": {"period": 0.01}}])",
                 R"([{"from": "u.y", "to": "id.u"}, {"from": "t.y", "to": "id.target"}, {"from": "w.y", "to": "id.learn"},
                     {"from": "id.y", "to": "log.u1"}, {"from": "id.x", "to": "log.u2"}])",
                 kSim);
}

// Hit 0: X = 0, so Z = Y = 0, E = T, δ = T, R = Cᵀ T; every correction is zero (Z, X(-1) and
// U(-1) are 0), so the weights keep their values whatever w is. X̂ = Cᵀ T, ŷ = tanh(C tanh X̂).
// Hit 1: X(1) = J ⊙ X̂ + B u.
TEST(RtnnIdentifier, CorrectsItsStateAlongTheGradient) {
  const std::string f = weights_file(std::string("{\"net\": ") + kNet + "}");
  auto r = run_json(identifier(f, 0.2, 0.0));
  const auto& rows = r.recorder.trace("log").rows;
  const double x0 = 0.3 * 0.2, x1 = -0.6 * 0.2;
  EXPECT_NEAR(rows[0][1], x0, 1e-16);
  EXPECT_NEAR(rows[0][2], x1, 1e-16);
  EXPECT_NEAR(rows[0][0], std::tanh(0.3 * std::tanh(x0) - 0.6 * std::tanh(x1)), 1e-16);
  // hit 1 (w = 0: the weights never change): forward at X(1), then the correction
  const double X1[2] = {0.5 * x0 + 0.2 * 0.7, -0.25 * x1 + 0.4 * 0.7};
  const double y1 = std::tanh(0.3 * std::tanh(X1[0]) - 0.6 * std::tanh(X1[1]));
  const double d = (1 - y1 * y1) * (0.2 - y1);
  const double R0 = (1 - std::pow(std::tanh(X1[0]), 2)) * 0.3 * d;
  const double R1 = (1 - std::pow(std::tanh(X1[1]), 2)) * -0.6 * d;
  EXPECT_NEAR(rows[1][1], X1[0] + R0, 1e-15);
  EXPECT_NEAR(rows[1][2], X1[1] + R1, 1e-15);
  std::filesystem::remove(f);
}

// With learn = 1, hit 1 updates C by η ΔC = η δ Zᵀ (momentum memory still 0) before the output.
TEST(RtnnIdentifier, LearnsOnlyWhenItsRuleIsActive) {
  const std::string f = weights_file(std::string("{\"net\": ") + kNet + "}");
  const auto frozen = run_json(identifier(f, 0.2, 0.0)).recorder.trace("log").rows;
  const auto learning = run_json(identifier(f, 0.2, 1.0)).recorder.trace("log").rows;
  EXPECT_EQ(frozen[0], learning[0]);  // nothing to learn from at hit 0
  EXPECT_NE(frozen[1][0], learning[1][0]);
  // the learnt output is closer to the target
  EXPECT_LT(std::fabs(0.2 - learning[2][0]), std::fabs(0.2 - frozen[2][0]));
  std::filesystem::remove(f);
}

TEST(RtnnIdentifier, RejectsBadInitialWeights) {
  const std::string wrong = weights_file(R"({"net": {"J": [0.5, 0.2], "B": [[0.2, 1]], "C": [[0.3, -0.6]]}})");
  EXPECT_NE(expect_rejected(identifier(wrong, 0, 0), "param.value", "/params/initial_weights").find("N = 2 rows"),
            std::string::npos);
  const std::string big = weights_file(R"({"net": {"J": [1.5, 0.2], "B": [[0.2], [1]], "C": [[0.3, -0.6]]}})");
  EXPECT_NE(expect_rejected(identifier(big, 0, 0), "param.value", "/params/initial_weights").find("|J_i|"),
            std::string::npos);
  EXPECT_NE(expect_rejected(identifier("/nonexistent/w.json", 0, 0), "param.value", "/params/initial_weights")
                .find("cannot read"),
            std::string::npos);
  const std::string garbage = weights_file("{\"net\": [1, 2");
  const std::string garbage_message = expect_rejected(identifier(garbage, 0, 0), "param.value", "/params/initial_weights");
  EXPECT_NE(garbage_message.find("not valid JSON: parse error at line 1, column 14"), std::string::npos) << garbage_message;
  EXPECT_EQ(garbage_message.find("json.exception"), std::string::npos) << garbage_message;  // the library's own tag
  const std::string overflow = weights_file(R"({"net": {"J": [1e400, 0.2], "B": [[0.2], [1]], "C": [[0.3, -0.6]]}})");
  const std::string overflow_message = expect_rejected(identifier(overflow, 0, 0), "param.value", "/params/initial_weights");
  EXPECT_NE(overflow_message.find("not valid JSON: number overflow parsing '1e400' (the largest number is about 1.8e308)"),
            std::string::npos)
      << overflow_message;
  std::filesystem::remove(overflow);
  // The rules of a diagram file hold for a weights file: a key twice in one object (the last
  // would win silently), or a NUL byte (the parser would stop there as at the end), is refused.
  const std::string twice = weights_file(R"({"net": {"J": [0.5, -0.25], "J": [0.1, 0.1], "B": [[0.2], [0.4]], "C": [[0.3, -0.6]]}})");
  EXPECT_NE(expect_rejected(identifier(twice, 0, 0), "param.value", "/params/initial_weights").find("the key \"J\" twice"),
            std::string::npos);
  std::filesystem::remove(twice);
  const std::string nul = weights_file(std::string("{\"net\": ") + kNet + "}" + std::string(1, '\0') + "garbage");
  EXPECT_NE(expect_rejected(identifier(nul, 0, 0), "param.value", "/params/initial_weights").find("a NUL byte"),
            std::string::npos);
  std::filesystem::remove(nul);
  const std::string ok = weights_file(std::string("{\"other\": ") + kNet + "}");
  EXPECT_NE(expect_rejected(identifier(ok, 0, 0), "param.value", "/params/initial_weights").find("JSON pointer"),
            std::string::npos);
  expect_rejected(identifier(ok, 0, 0, R"(, "J_range": [0.5, 1.2])"), "param.value", "/params/J_range");
  std::filesystem::remove(wrong);
  std::filesystem::remove(big);
  std::filesystem::remove(garbage);
  std::filesystem::remove(ok);
}

std::string controller(const std::string& type, double error, double learn, const std::string& input_width = "1") {
  return diagram(R"([{"id": "u", "type": "sine", "params": {"period": 0.01, "amplitude": 0.5, "bias": 0.2}},
                     {"id": "e", "type": "constant", "params": {"value": )" +
                     std::to_string(error) + R"(}},
                     {"id": "w", "type": "constant", "params": {"value": )" +
                     std::to_string(learn) + R"(}},
                     {"id": "c", "type": ")" +
                     type + R"(", "params": {"M": )" + input_width + R"(, "seed": 3, "stream": "same"}},
                     {"id": "log", "type": "scope", "params": {"period": 0.01}}])",
                 R"([{"from": "u.y", "to": "c.u"}, {"from": "e.y", "to": "c.error"}, {"from": "w.y", "to": "c.learn"},
                     {"from": "c.y", "to": "log.u1"}])",
                 R"({"t_end": 0.1, "solver": "rk4", "max_step": 0.01})");
}

// Hit 0 has nothing to learn from; at hit 1 the snapshot of hit 0 has Z = 0 and X(-1) = u(-1) = 0,
// so every correction is zero; hit 2 (Z(1) = tanh(B u(0)), u(0) = 0.2) is the first whose output
// shows learning.
TEST(RtnnController, LearnsFromTheSnapshotOfThePreviousControl) {
  const auto frozen = run_json(controller("ff_controller", 0.3, 0.0)).recorder.trace("log").column("c.y");
  const auto learning = run_json(controller("ff_controller", 0.3, 1.0)).recorder.trace("log").column("c.y");
  EXPECT_EQ(frozen[0], learning[0]);
  EXPECT_EQ(frozen[1], learning[1]);
  EXPECT_NE(frozen[2], learning[2]);
}

// U = −N_FB + N_FF: the feedback controller learns with E = −error, the feedforward with +error.
TEST(RtnnController, FeedbackLearnsWithTheOppositeSign) {
  const auto fb = run_json(controller("fb_controller", 0.3, 1.0, "1")).recorder.trace("log").column("c.y");
  const auto ff = run_json(controller("ff_controller", -0.3, 1.0)).recorder.trace("log").column("c.y");
  const auto ff_same = run_json(controller("ff_controller", 0.3, 1.0)).recorder.trace("log").column("c.y");
  EXPECT_EQ(fb, ff);  // same seed and stream: the same network
  EXPECT_NE(fb[5], ff_same[5]);
}

TEST(RtnnController, ChecksItsInputWidthAgainstM) {
  const auto diags = rejection(controller("fb_controller", 0.3, 1.0, "5"));
  ASSERT_FALSE(diags.empty());
  EXPECT_EQ(diags[0].id, "connect.width") << describe(diags);
}

}  // namespace
}  // namespace blockflow::testing
