// Plugins: loading, the search rules, and every way a library is refused, each message pinned.
// The libraries are built in tests/plugins/ (BLOCKFLOW_TEST_PLUGIN_DIR); the installed,
// out-of-tree path is tests/plugin_install_test.sh.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "blockflow/diagram_builder.h"
#include "blockflow/plugin_api.h"
#include "blockflow/plugin_loader.h"
#include "blockflow/version.h"
#include "support/test_util.h"

namespace blockflow::testing {
namespace {

namespace fs = std::filesystem;

std::string lib(const std::string& target) {
  return (fs::path(BLOCKFLOW_TEST_PLUGIN_DIR) / ("lib" + target + ".so")).string();
}

class Plugins : public TempFolderTest {
 protected:
  // The error lines of a command's output, without the "N errors" summary.
  static std::vector<std::string> errors(const std::string& out) {
    std::vector<std::string> v;
    std::istringstream in(out);
    for (std::string line; std::getline(in, line);)
      if (line.rfind("error[", 0) == 0) v.push_back(line);
    return v;
  }
  // `blockflow plugins LIB`: exit 2 and exactly one error line, returned.
  static std::string refusal(const std::string& library) {
    std::string out;
    EXPECT_EQ(run_cli("plugins " + library, &out), 2) << out;
    auto e = errors(out);
    EXPECT_EQ(e.size(), 1u) << out;
    return e.empty() ? out : e.front();
  }
};

const std::string kWhere = "(command line): plugin library ";

// ---- each refusal, its message pinned ----

TEST_F(Plugins, MissingFile) {
  const std::string p = (dir_ / "nowhere" / "libmissing.so").string();
  EXPECT_EQ(refusal(p), "error[plugin.not_found] " + kWhere + p + ": no such file");
}

TEST_F(Plugins, MissingRelativeFileSaysWhatItIsRelativeTo) {
  std::string out;
  const auto d = write("d.json", R"({"blockflow": 1, "simulation": {"t_end": 1},
    "blocks": [{"id": "c", "type": "constant"}]})");
  EXPECT_EQ(run_cli("validate " + d + " --plugin ./libmissing.so", &out), 2);
  EXPECT_EQ(errors(out), std::vector<std::string>{"error[plugin.not_found] --plugin: plugin library " +
                                                  (fs::current_path() / "libmissing.so").string() +
                                                  ": no such file (\"./libmissing.so\" is relative to the current folder)"})
      << out;
}

TEST_F(Plugins, NotASharedLibrary) {
  const auto p = write("libfake.so", std::string(200, '#') + "\nthis is a text file, not an ELF shared object\n");
  EXPECT_EQ(refusal(p), "error[plugin.not_loadable] " + kWhere + p + ": cannot be loaded as a shared library: invalid ELF header");
}

TEST_F(Plugins, AFolderIsNotALibrary) {
  fs::create_directories(dir_ / "libdir.so");
  const std::string p = (dir_ / "libdir.so").string();
  EXPECT_EQ(refusal(p), "error[plugin.not_loadable] " + kWhere + p + ": not a file; expected a shared library (.so)");
}

TEST_F(Plugins, NoEntryPoint) {
  EXPECT_EQ(refusal(lib("testnoentry")),
            "error[plugin.no_entry_point] " + kWhere + lib("testnoentry") +
                ": has no entry point blockflow_plugin_info(); a plugin defines it with BLOCKFLOW_PLUGIN(name, version, "
                "register_fn) from blockflow/plugin_api.h");
}

TEST_F(Plugins, WrongApiVersionNamesBothVersions) {
  EXPECT_EQ(refusal(lib("testwrongapi")),
            "error[plugin.api_version] " + kWhere + lib("testwrongapi") +
                ": built for blockflow plugin API version 99; this blockflow (" BLOCKFLOW_VERSION
                ") loads plugin API version 1; rebuild the plugin against this blockflow");
}

TEST_F(Plugins, WrongStructSize) {
  EXPECT_EQ(refusal(lib("testwrongsize")),
            "error[plugin.struct_size] " + kWhere + lib("testwrongsize") +
                ": its BlockflowPluginInfo is 8 bytes; plugin API version 1 has " +
                std::to_string(sizeof(BlockflowPluginInfo)) + "; rebuild the plugin against this blockflow");
}

TEST_F(Plugins, FingerprintMismatchNamesBoth) {
  EXPECT_EQ(refusal(lib("testfingerprint")),
            "error[plugin.fingerprint] " + kWhere + lib("testfingerprint") +
                ": built with \"gcc 4.8.5; libstdc++ 4 (20150623), _GLIBCXX_USE_CXX11_ABI=0\"; this blockflow was built with \"" +
                engine_build_fingerprint() + "\"; rebuild the plugin with the same compiler and libraries");
}

TEST_F(Plugins, TypeNameOfABuiltinNamesBothOwners) {
  EXPECT_EQ(refusal(lib("testdup")),
            "error[registry.duplicate] " + kWhere + lib("testdup") +
                " (plugin \"testdup\"): block type 'gain' is registered twice: by builtin and by testdup; none of its "
                "block types was registered");
}

TEST_F(Plugins, TypeNameOfAnotherPluginNamesBothOwners) {
  std::string out;
  EXPECT_EQ(run_cli("plugins " + lib("testgood") + " " + lib("testother"), &out), 2) << out;
  EXPECT_EQ(errors(out), std::vector<std::string>{"error[registry.duplicate] " + kWhere + lib("testother") +
                                                  " (plugin \"testother\"): block type 'test_offset' is registered twice: "
                                                  "by testgood and by testother; none of its block types was registered"})
      << out;
}

TEST_F(Plugins, ThrowingRegistration) {
  EXPECT_EQ(refusal(lib("testthrow")),
            "error[plugin.register] " + kWhere + lib("testthrow") +
                " (plugin \"testthrow\"): register_blocks threw: calibration table /nonexistent/table.csv cannot be read; "
                "none of its block types was registered");
}

TEST_F(Plugins, TwoLibrariesWithOnePluginName) {
  fs::create_directories(dir_ / "copy");
  fs::copy_file(lib("testgood"), dir_ / "copy" / "libtestgood.so");
  const std::string copy = (dir_ / "copy" / "libtestgood.so").string();
  std::string out;
  EXPECT_EQ(run_cli("plugins " + lib("testgood") + " " + copy, &out), 2) << out;
  EXPECT_EQ(errors(out), std::vector<std::string>{"error[plugin.duplicate_name] " + kWhere + copy +
                                                  ": plugin name \"testgood\" is already used by " + lib("testgood")})
      << out;
}

// ---- a refused plugin leaves nothing behind; the others load ----

TEST_F(Plugins, RefusedPluginsRegisterNothingAndDoNotStopTheOthers) {
  Registry registry;
  register_builtin_blocks(registry);
  const std::size_t builtin = registry.types().size();
  PluginLoader loader(registry, {});
  Diagnostics diags;
  EXPECT_FALSE(loader.load({lib("testdup"), {}, "t", 0}, diags));    // registered testdup_doubler, then clashed
  EXPECT_FALSE(loader.load({lib("testthrow"), {}, "t", 0}, diags));  // registered testthrow_zero, then threw
  EXPECT_TRUE(loader.load({lib("testgood"), {}, "t", 0}, diags));
  EXPECT_EQ(diags.size(), 2u);
  EXPECT_EQ(registry.find("testdup_doubler"), nullptr);
  EXPECT_EQ(registry.find("testthrow_zero"), nullptr);
  EXPECT_EQ(registry.find("gain")->owner, "builtin");
  ASSERT_NE(registry.find("test_offset"), nullptr);
  EXPECT_EQ(registry.find("test_offset")->owner, "testgood");
  EXPECT_EQ(registry.types().size(), builtin + 1);
  ASSERT_EQ(loader.loaded().size(), 1u);
  EXPECT_EQ(loader.loaded()[0].name, "testgood");
  EXPECT_EQ(loader.loaded()[0].version, "2.5.1");
  EXPECT_EQ(loader.loaded()[0].types, std::vector<std::string>{"test_offset"});
}

TEST_F(Plugins, PluginsCommandListsTheGoodAndExplainsTheBad) {
  const auto fake = write("libfake.so", std::string(200, '#'));
  std::string out;
  EXPECT_EQ(run_cli("plugins " + lib("testnoentry") + " " + lib("testgood") + " " + fake + " " + lib("testthrow"), &out), 2);
  EXPECT_NE(out.find("testgood 2.5.1  " + lib("testgood") + "\n  test_offset        test\n"), std::string::npos) << out;
  const auto e = errors(out);
  ASSERT_EQ(e.size(), 3u) << out;
  EXPECT_EQ(e[0].rfind("error[plugin.no_entry_point]", 0), 0u);
  EXPECT_EQ(e[1].rfind("error[plugin.not_loadable]", 0), 0u);
  EXPECT_EQ(e[2].rfind("error[plugin.register]", 0), 0u);
  EXPECT_NE(out.find("blockflow plugins: 3 errors"), std::string::npos) << out;
  EXPECT_EQ(out.rfind("blockflow " BLOCKFLOW_VERSION ", plugin API 1, built with ", 0), 0u) << out;
}

TEST_F(Plugins, BlocksCommandShowsPluginTypesAndTheirOwner) {
  std::string out;
  ASSERT_EQ(run_cli("blocks --plugin " + lib("testgood"), &out), 0) << out;
  // The name column is as wide as the longest type name (discrete_transfer_function), the
  // category column 11 wide (no category is longer): each column starts at one place.
  const std::string name_pad(std::string("discrete_transfer_function").size() - std::string("test_offset").size() + 1, ' ');
  const std::string category_pad(11 - std::string("test").size() + 1, ' ');
  EXPECT_NE(out.find("\ntest_offset" + name_pad + "test" + category_pad + "Adds a constant: y = u + offset.  [testgood]\n"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("\ndiscrete_transfer_function discrete    Y(z)/U(z)"), std::string::npos) << out;
  ASSERT_EQ(run_cli("blocks test_offset --plugin " + lib("testgood"), &out), 0) << out;
  EXPECT_EQ(out.rfind("test_offset (test, from testgood)", 0), 0u) << out;
  EXPECT_EQ(run_cli("blocks --plugin " + lib("testnoentry"), &out), 2) << out;
}

// ---- where libraries are looked for ----

const char* kOffsetDiagram = R"({
  "blockflow": 1, "name": "offset",
  "plugins": [%s],
  "simulation": { "t_end": 0.3, "solver": "euler", "max_step": 0.1 },
  "blocks": [
    { "id": "c", "type": "constant", "params": { "value": 2 } },
    { "id": "o", "type": "test_offset", "params": { "offset": 0.25 } },
    { "id": "log", "type": "scope", "params": { "period": 0.1 } }
  ],
  "connections": [ { "from": "c.y", "to": "o.u" }, { "from": "o.y", "to": "log.u1" } ]
})";

std::string offset_diagram(const std::string& plugins) {
  std::string s = kOffsetDiagram;
  return s.replace(s.find("%s"), 2, plugins);
}

TEST_F(Plugins, DiagramPluginPathsAreRelativeToTheDiagramsFolder) {
  fs::create_directories(dir_ / "lib");
  fs::copy_file(lib("testgood"), dir_ / "lib" / "libtestgood.so");
  const auto d = write("diagrams/offset.json", offset_diagram(R"("../lib/libtestgood.so")"));
  std::string out;
  // run from the test's folder, not the diagram's
  ASSERT_EQ(run_cli("run " + d + " -q --out " + (dir_ / "out").string(), &out), 0) << out;
  std::ifstream csv(dir_ / "out" / "log.csv");
  std::stringstream ss;
  ss << csv.rdbuf();
  EXPECT_EQ(ss.str(), "t,o.y\n0,2.25\n0.1,2.25\n0.2,2.25\n");
}

TEST_F(Plugins, DiagramPluginErrorsPointAtTheEntryAndComeWithTheDiagramsOtherProblems) {
  const auto d = write("d.json", offset_diagram(R"(
    "./libnope.so")"));
  std::string out;
  EXPECT_EQ(run_cli("validate " + d, &out), 2) << out;
  const auto e = errors(out);
  ASSERT_EQ(e.size(), 2u) << out;
  EXPECT_EQ(e[0], "error[plugin.not_found] /plugins/0: plugin library " + (dir_ / "libnope.so").string() +
                      ": no such file (\"./libnope.so\" is relative to " + dir_.string() + ") (line 4)");
  EXPECT_EQ(e[1].rfind("error[block.unknown_type] /blocks/1/type: block 'o' has unknown type 'test_offset'", 0), 0u) << e[1];
}

TEST_F(Plugins, PluginsKeyMustBeAnArrayOfNonEmptyStrings) {
  std::string out;
  EXPECT_EQ(run_cli("validate " + write("d.json", offset_diagram(R"("", 3)")), &out), 2);
  const auto e = errors(out);
  ASSERT_GE(e.size(), 2u) << out;
  EXPECT_EQ(e[0].rfind("error[diagram.type] /plugins/0: expected a plugin library: a path", 0), 0u) << e[0];
  EXPECT_NE(e[0].find(", got \"\""), std::string::npos) << e[0];
  EXPECT_NE(e[1].find(", got number"), std::string::npos) << e[1];
}

TEST_F(Plugins, NamesWithoutASlashComeFromBlockflowPluginPath) {
  std::string out;
  const std::string env = "BLOCKFLOW_PLUGIN_PATH=" + (dir_ / "empty").string() + "::" + BLOCKFLOW_TEST_PLUGIN_DIR + " ";
  const auto d = write("offset.json", offset_diagram(R"("libtestgood.so")"));
  // run_cli prefixes the CLI path; put the variable in front through env(1)
  const std::string cli = std::string(BLOCKFLOW_CLI);
  EXPECT_EQ(run_shell("env " + env + cli + " validate " + d, &out), 0) << out;
  // A relative folder of the path is relative to the current folder, not to the diagram's.
  const fs::path plugin_dir(BLOCKFLOW_TEST_PLUGIN_DIR);
  EXPECT_EQ(run_shell("cd " + plugin_dir.parent_path().string() + " && env BLOCKFLOW_PLUGIN_PATH=" + plugin_dir.filename().string() +
                   " " + cli + " validate " + d, &out),
            0) << out;
  EXPECT_EQ(run_shell("env " + env + cli + " plugins libtestgood.so", &out), 0) << out;
  EXPECT_NE(out.find("testgood 2.5.1  " + lib("testgood")), std::string::npos) << out;
  // With no argument, `plugins` lists every .so of the path's folders.
  EXPECT_EQ(run_shell("env BLOCKFLOW_PLUGIN_PATH=" + std::string(BLOCKFLOW_TEST_PLUGIN_DIR) + " " + cli + " plugins", &out), 2) << out;
  EXPECT_NE(out.find("testgood 2.5.1"), std::string::npos) << out;
  EXPECT_EQ(errors(out).size(), 7u) << out;  // every library but testgood is one of the broken ones
  // Not found: the folders are named; the diagram's folder is not searched, but the message says how to load from it.
  fs::copy_file(lib("testgood"), dir_ / "libhere.so");
  const auto d2 = write("here.json", offset_diagram(R"("libhere.so")"));
  EXPECT_EQ(run_shell("env " + env + cli + " validate " + d2, &out), 2) << out;
  EXPECT_EQ(errors(out).at(0), "error[plugin.not_found] /plugins/0: plugin library \"libhere.so\": not found in "
                               "BLOCKFLOW_PLUGIN_PATH (" + (dir_ / "empty").string() + ", " + BLOCKFLOW_TEST_PLUGIN_DIR +
                               "); to load " + (dir_ / "libhere.so").string() + ", write \"./libhere.so\" (line 3)");
  // A diagram in a subfolder, run from the folder that has the library: the hint names that file.
  const auto d3 = write("sub/here.json", offset_diagram(R"("libhere.so")"));
  EXPECT_EQ(run_shell("cd " + dir_.string() + " && env " + env + cli + " validate " + d3, &out), 2) << out;
  EXPECT_NE(errors(out).at(0).find("; to load " + (dir_ / "libhere.so").string() +
                                   ", write its path relative to the diagram's folder, \"../libhere.so\""),
            std::string::npos)
      << out;
  // The same diagram named by a relative path through '..' (the folder's spelling is not normal).
  fs::create_directories(dir_ / "other");
  write("sub/here.json", offset_diagram(R"("libhere.so")"));
  EXPECT_EQ(run_shell("cd " + dir_.string() + " && env " + env + cli + " validate other/../sub/here.json", &out), 2) << out;
  EXPECT_NE(errors(out).at(0).find(", write its path relative to the diagram's folder, \"../libhere.so\""), std::string::npos)
      << out;
  // And that path works.
  write("sub/here.json", offset_diagram(R"("../libhere.so")"));
  EXPECT_EQ(run_shell("cd " + dir_.string() + " && env " + env + cli + " validate " + d3, &out), 0) << out;
  EXPECT_EQ(run_shell("env -u BLOCKFLOW_PLUGIN_PATH " + cli + " validate " + d2, &out), 2) << out;
  EXPECT_EQ(errors(out).at(0).rfind("error[plugin.not_found] /plugins/0: plugin library \"libhere.so\": not found: a name "
                                    "without a '/' is looked up in BLOCKFLOW_PLUGIN_PATH, which is not set", 0), 0u) << out;
}

TEST_F(Plugins, TheSameLibraryAskedForTwiceIsLoadedOnce) {
  const auto d = write("offset.json", offset_diagram("\"" + lib("testgood") + "\""));
  std::string out;
  EXPECT_EQ(run_cli("validate " + d + " --plugin " + lib("testgood") + " --plugin " + lib("testgood"), &out), 0) << out;
}

TEST_F(Plugins, SearchPathSkipsEmptyEntries) {
  setenv("BLOCKFLOW_PLUGIN_PATH", ":/a::b:", 1);
  EXPECT_EQ(PluginLoader::search_path_from_environment(), (std::vector<fs::path>{"/a", "b"}));
  unsetenv("BLOCKFLOW_PLUGIN_PATH");
  EXPECT_TRUE(PluginLoader::search_path_from_environment().empty());
}

// ---- lifetime: a Diagram keeps its plugins' code loaded ----

TEST_F(Plugins, ADiagramOutlivesTheRegistryItWasBuiltFrom) {
  std::unique_ptr<Diagram> diagram;
  DiagramSpec spec = parse_diagram(offset_diagram(""), "offset.json");
  {
    Registry registry;
    register_builtin_blocks(registry);
    PluginLoader loader(registry, {});
    Diagnostics diags;
    ASSERT_TRUE(loader.load({lib("testgood"), {}, "t", 0}, diags));
    diagram = build_diagram(spec, registry);
  }  // the Registry and its handle are gone; the Diagram still holds the library
  Simulator sim(*diagram, spec.simulation);
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  EXPECT_EQ(rec.trace("log").column("o.y"), (std::vector<double>{2.25, 2.25, 2.25}));
  diagram.reset();  // the blocks' destructors run in the library: it must still be there
}

// ---- the fingerprint ----

TEST(PluginApi, FingerprintNamesCompilerStdlibAbiAndVersions) {
  // The engine's copy was expanded inside libblockflow, this one here: same build, same text.
  EXPECT_STREQ(engine_build_fingerprint(), BLOCKFLOW_BUILD_FINGERPRINT);
  const std::string f = engine_build_fingerprint();
  EXPECT_EQ(f.rfind("gcc " __VERSION__ "; libstdc++ ", 0), 0u) << f;
  EXPECT_NE(f.find("_GLIBCXX_USE_CXX11_ABI=" + std::to_string(_GLIBCXX_USE_CXX11_ABI)), std::string::npos) << f;
  EXPECT_NE(f.find("; Eigen 3.4."), std::string::npos) << f;
  EXPECT_NE(f.find("; nlohmann_json 3.11."), std::string::npos) << f;
  EXPECT_NE(f.find("; blockflow " BLOCKFLOW_VERSION), std::string::npos) << f;
}

}  // namespace
}  // namespace blockflow::testing
