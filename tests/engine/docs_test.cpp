// The documentation names every error id the code can emit: docs/diagram-format.md's error
// table (and the paragraphs under it) is where a person looks an id up.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

namespace blockflow::testing {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

TEST(Docs, TheErrorTableNamesEveryIdTheCodeEmits) {
  const fs::path root = BLOCKFLOW_SOURCE_DIR;
  // Where ids are written: the first argument of a diagnostic or an error, an id given last
  // (ParamError(param, message, "param.type")), and "error[id]" in printed text.
  const std::regex first_arg(R"re((?:\badd|DiagramError|RunError|BlockError)\(\s*"([a-z_]+(?:\.[a-z_]+)?)")re");
  const std::regex last_arg(R"re(,\s*"([a-z_]+\.[a-z_]+)"\s*\))re");
  const std::regex printed(R"re(error\[([a-z_]+(?:\.[a-z_]+)?)\])re");
  std::set<std::string> ids;
  for (const char* dir : {"engine", "tools", "blocks"})
    for (const auto& e : fs::recursive_directory_iterator(root / dir)) {
      const auto ext = e.path().extension();
      if (!e.is_regular_file() || (ext != ".cpp" && ext != ".h")) continue;
      const std::string text = slurp(e.path());
      for (const auto* re : {&first_arg, &last_arg, &printed})
        for (std::sregex_iterator it(text.begin(), text.end(), *re), end; it != end; ++it) ids.insert((*it)[1]);
    }
  ids.erase("id");  // "error[id] pointer: message" describes the format
  // Sanity: the scan finds ids of each kind of call site.
  for (const char* known : {"json.parse", "run.nonfinite", "param.type", "cli.usage", "run.interrupted", "algebraic_loop"})
    EXPECT_TRUE(ids.count(known)) << known << " was not found in the sources: the scan is broken";
  const std::string doc = slurp(root / "docs" / "diagram-format.md");
  for (const auto& id : ids) EXPECT_NE(doc.find("`" + id + "`"), std::string::npos) << id << " is not in docs/diagram-format.md";
}

}  // namespace
}  // namespace blockflow::testing
