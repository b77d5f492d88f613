// What the loader makes of a valid file: references, literal dollars, the default name.
#include <gtest/gtest.h>

#include <limits>

#include "blockflow/diagram_spec.h"
#include "blockflow/errors.h"

namespace blockflow::testing {
namespace {

const char* kScope = R"({"blockflow": 1, "parameters": {"lbl": "$$x", "both": ["$$a", "b"]},
  "simulation": {"t_end": 1},
  "blocks": [{"id": "s", "type": "scope", "params": {"labels": "$both", "title": "$lbl", "file": "$$y"}}],
  "connections": []})";

// "$$x" is the string "$x" wherever it is written: in a block, and as (or inside) a diagram
// parameter's value that a block refers to.
TEST(Loader, ADoubleDollarIsALiteralDollarAlsoInADiagramParameter) {
  const DiagramSpec spec = parse_diagram(kScope, "scope.json");
  ASSERT_EQ(spec.blocks.size(), 1u);
  const auto& p = spec.blocks[0].params;
  EXPECT_EQ(p.at("title"), "$x");
  EXPECT_EQ(p.at("labels"), nlohmann::json::array({"$a", "b"}));
  EXPECT_EQ(p.at("file"), "$y");
}

// Without "name", the file's stem with every character a name may not have replaced by '_'.
TEST(Loader, TheDefaultNameIsTheFileStemMadeValid) {
  const std::string no_name = R"({"blockflow": 1, "simulation": {"t_end": 1},
    "blocks": [{"id": "c", "type": "constant"}], "connections": []})";
  EXPECT_EQ(parse_diagram(no_name, "dir/my lag.json").name, "my_lag");
  EXPECT_EQ(parse_diagram(no_name, "dir/lag-2.v1.json").name, "lag-2.v1");
  EXPECT_EQ(parse_diagram(no_name, "dir/.hidden.json").name, "diagram");  // a name may not start with '.'
}

// LoadOptions::t_end from a program (the command line checks its text first): not finite is
// sim.value, not a NaN written into the document.
TEST(Loader, ANonFiniteTEndOverrideIsRefused) {
  LoadOptions o;
  o.t_end = std::numeric_limits<double>::quiet_NaN();
  try {
    (void)parse_diagram(kScope, "scope.json", o);
    FAIL() << "accepted";
  } catch (const DiagramError& e) {
    EXPECT_TRUE(e.has("sim.value")) << e.what();
    EXPECT_NE(std::string(e.what()).find("got nan"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace blockflow::testing
