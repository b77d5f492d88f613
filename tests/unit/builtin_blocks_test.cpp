// The registry as `blockflow blocks` and the generated docs see it: every built-in type, in its
// category, documented.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "blockflow/registry.h"
#include "support/test_util.h"

namespace {

TEST(BuiltinBlocks, RegistersEveryTypeInItsCategory) {
  const std::map<std::string, std::string> expected = {
      {"constant", "sources"},
      {"step", "sources"},
      {"sine", "sources"},
      {"clock", "sources"},
      {"gain", "math"},
      {"sum", "math"},
      {"product", "math"},
      {"saturation", "math"},
      {"mux", "math"},
      {"demux", "math"},
      {"unit_delay", "discrete"},
      {"zero_order_hold", "discrete"},
      {"integrator", "continuous"},
      {"state_space", "continuous"},
      {"transfer_function", "continuous"},
      {"discrete_transfer_function", "discrete"},
      {"scope", "sinks"},
  };
  const blockflow::Registry& registry = blockflow::testing::builtin_registry();
  for (const auto& [type, category] : expected) {
    const blockflow::BlockTypeInfo* info = registry.find(type);
    ASSERT_NE(info, nullptr) << type;
    EXPECT_EQ(info->category, category) << type;
    EXPECT_EQ(info->owner, "builtin") << type;
    EXPECT_FALSE(info->doc.empty()) << type;
    EXPECT_TRUE(info->factory) << type;
    for (const auto& p : info->params) EXPECT_FALSE(p.doc.empty()) << type << "." << p.name;
  }
}

TEST(BuiltinBlocks, RegisteringTwiceIsADuplicate) {
  blockflow::Registry registry;
  blockflow::register_builtin_blocks(registry);
  try {
    blockflow::register_builtin_blocks(registry);
    ADD_FAILURE() << "a second registration must fail";
  } catch (const blockflow::DiagramError& e) {
    EXPECT_TRUE(e.has("registry.duplicate"));
  }
}

}  // namespace
