// Values given on the command line are held to the same rules as the file's: exit 2 and a
// message naming what is wrong, never a crash (the probes of tests/bad cover the files).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/test_util.h"

namespace blockflow::testing {
namespace {

namespace fs = std::filesystem;

class CliInput : public TempFolderTest {
 protected:
  std::string lag() {
    return write("lag.json", R"({"blockflow": 1, "parameters": {"K": 2},
      "simulation": {"t_end": 1},
      "blocks": [{"id": "u", "type": "constant", "params": {"value": "$K"}},
                 {"id": "y", "type": "integrator", "params": {"initial": 0}},
                 {"id": "log", "type": "scope"}],
      "connections": [{"from": "u.y", "to": "y.u"}, {"from": "y.y", "to": "log.u1"}]})");
  }
};

// 20 000 nested arrays segfaulted (the stack) before the depth was checked; the limit is the
// file's, 100 levels.
TEST_F(CliInput, ADeeplyNestedSetValueIsRefused) {
  const std::string deep = std::string(20000, '[') + std::string(20000, ']');
  std::string out;
  EXPECT_EQ(run_cli("validate " + lag() + " --set 'y.initial=" + deep + "'", &out), 2) << out.substr(0, 400);
  EXPECT_NE(out.find("error[json.too_deep]"), std::string::npos) << out.substr(0, 400);
  EXPECT_NE(out.find("20000 levels deep"), std::string::npos) << out.substr(0, 400);
  EXPECT_EQ(run_cli("sweep " + lag() + " --values 'y.initial=0," + deep + "'", &out), 2) << out.substr(0, 400);
  EXPECT_NE(out.find("error[json.too_deep] --values"), std::string::npos) << out.substr(0, 400);
  EXPECT_EQ(run_cli("validate " + lag() + " --set 'y.initial=" + std::string(100, '[') + std::string(100, ']') + "'", &out), 2);
  EXPECT_EQ(out.find("json.too_deep"), std::string::npos) << out;  // 100 is allowed (and then the wrong type)
}

// As in a file, a key twice in one object is refused (a reader would keep one of them).
TEST_F(CliInput, ADuplicateKeyInASetValueIsRefused) {
  std::string out;
  EXPECT_EQ(run_cli("validate " + lag() + " --set 'y.initial={\"a\": 1, \"a\": 2}'", &out), 2) << out;
  EXPECT_NE(out.find("error[json.duplicate_key] --set: y.initial: the value has the key at /a twice"), std::string::npos) << out;
}

TEST_F(CliInput, ANumberTooLargeForADoubleIsRefused) {
  std::string out;
  EXPECT_EQ(run_cli("validate " + lag() + " --set K=1e400", &out), 2) << out;
  EXPECT_NE(out.find("error[cli.set] --set: K: 1e400 is a number too large for a double"), std::string::npos) << out;
}

// An override of a simulation setting does not replace a "simulation" that is not an object.
TEST_F(CliInput, AnOverrideDoesNotHideABrokenSimulation) {
  const std::string d = write("broken.json", R"({"blockflow": 1, "simulation": [5],
      "blocks": [{"id": "u", "type": "constant"}, {"id": "log", "type": "scope"}],
      "connections": [{"from": "u.y", "to": "log.u1"}]})");
  for (const char* extra : {"--t-end 5", "--set simulation.t_end=5"}) {
    std::string out;
    EXPECT_EQ(run_cli("validate " + d + " " + extra, &out), 2) << extra << ": " << out;
    EXPECT_NE(out.find("error[diagram.type] /simulation"), std::string::npos) << extra << ": " << out;
  }
}

TEST_F(CliInput, AFolderGivenAsTheDiagramIsNamedSo) {
  std::string out;
  EXPECT_EQ(run_cli("validate " + dir_.string(), &out), 2) << out;
  EXPECT_NE(out.find("error[file.read] (diagram): " + dir_.string() + ": is a folder; expected a diagram file"), std::string::npos) << out;
}

// A sweep of a diagram without metrics says so instead of printing empty mean and worst rows.
TEST_F(CliInput, ASweepWithoutMetricsSaysSo) {
  std::string out;
  EXPECT_EQ(run_cli("sweep " + lag() + " --values K=1,2", &out), 0) << out;
  EXPECT_NE(out.find("(no metrics: no block of the diagram reports one; mse does)"), std::string::npos) << out;
  EXPECT_EQ(out.find("mean"), std::string::npos) << out;
}

// The commas inside a JSON array or string belong to the value: [1,2],[3] is two values.
TEST_F(CliInput, SweepValuesMayBeArrays) {
  std::string out;
  EXPECT_EQ(run_cli("sweep " + lag() + " --json --values 'K=[1,2],[3]'", &out), 0) << out;
  const auto j = nlohmann::json::parse(out);
  ASSERT_EQ(j["runs"].size(), 2u) << out;
  EXPECT_EQ(j["runs"][0]["value"], nlohmann::json::array({1, 2}));
  EXPECT_EQ(j["runs"][1]["value"], nlohmann::json::array({3}));
  // The string "a,b" is one value (not a number: its run is refused, named with the whole string).
  EXPECT_EQ(run_cli("sweep " + lag() + " --values 'K=1,\"a,b\"'", &out), 2) << out;
  EXPECT_NE(out.find("(in the run with K = \"a,b\" of --values)"), std::string::npos) << out;
}

// A name that is not the diagram's is blamed on the option that gave it, --values or --set.
TEST_F(CliInput, AWrongNameIsBlamedOnItsOption) {
  std::string out;
  EXPECT_EQ(run_cli("sweep " + lag() + " --values Kx=1,2", &out), 2) << out;
  EXPECT_NE(out.find("error[cli.set] /parameters: --values Kx: the diagram has no parameter 'Kx'; did you mean 'K'?"),
            std::string::npos) << out;
  EXPECT_NE(out.find("use --values block.param=value for a block's"), std::string::npos) << out;
  EXPECT_EQ(run_cli("sweep " + lag() + " --values yy.initial=1,2", &out), 2) << out;
  EXPECT_NE(out.find("--values yy.initial: the diagram has no block 'yy'"), std::string::npos) << out;
  EXPECT_EQ(run_cli("sweep " + lag() + " --values K=1,2 --set yy.initial=1", &out), 2) << out;
  EXPECT_NE(out.find("--set yy.initial: the diagram has no block 'yy'"), std::string::npos) << out;
}

}  // namespace
}  // namespace blockflow::testing
