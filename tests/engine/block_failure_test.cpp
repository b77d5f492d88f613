// A block's own code that throws (a bug in a plugin, a library call that fails) is reported as
// an error naming the block and the call, never as a crash: while the diagram is built,
// DiagramError block.factory / block.failed at the block's JSON pointer (exit 2); while time
// runs, RunError run.block with the time (exit 3). Also for a throw of something that is not a
// std::exception.
#include <gtest/gtest.h>

#include <optional>

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>

#include "blockflow/diagram_builder.h"
#include "blockflow/diagram_spec.h"
#include "blockflow/plugin_loader.h"
#include "support/test_util.h"

namespace blockflow::testing {
namespace {

std::string faulty_library() { return (std::filesystem::path(BLOCKFLOW_TEST_PLUGIN_DIR) / "libtestfaulty.so").string(); }

// The built-in blocks and the plugin's "faulty" type (tests/plugins/faulty.cpp): throws from
// the call its `where` names, from t >= `from` on, a std::runtime_error or (plain) an int.
const Registry& faulty_registry() {
  static const Registry* const r = [] {
    auto* reg = new Registry;
    register_builtin_blocks(*reg);
    Diagnostics diags;
    PluginLoader loader(*reg, {});
    EXPECT_TRUE(loader.load({faulty_library(), {}, "test", 0}, diags));
    return reg;
  }();
  return *r;
}

std::string diagram(const std::string& where, bool plain, double from = 0.5) {
  return R"({"blockflow": 1, "simulation": {"t_end": 1, "solver": "rk4", "max_step": 0.1},
    "blocks": [{"id": "k", "type": "constant", "params": {"value": 1}},
               {"id": "bad", "type": "faulty", "params": {"where": ")" +
         where + R"(", "plain": )" + (plain ? "true" : "false") + R"(, "from": )" + std::to_string(from) + R"(}},
               {"id": "s", "type": "scope", "params": {"period": 0.1}}],
    "connections": [{"from": "k.y", "to": "bad.u"}, {"from": "bad.y", "to": "s.u1"}]})";
}

// Builds (and makes the Simulator, which asks initialize()); the error of a rejected build.
std::vector<Diagnostic> build_error(const std::string& where, bool plain) {
  const Registry& registry = faulty_registry();
  try {
    const auto d = build_diagram(parse_diagram(diagram(where, plain), "faulty.json"), registry);
    SimulationSettings s;
    s.t_end = 1.0;
    Simulator sim(*d, s);
  } catch (const DiagramError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << where << " did not fail the build";
  return {};
}

TEST(BlockFailure, WhileBuildingItIsTheBlocksErrorAtItsPointer) {
  for (bool plain : {false, true}) {
    for (const char* where : {"constructor", "resolve_widths", "initialize"}) {
      SCOPED_TRACE(std::string(where) + (plain ? " (int)" : " (std::runtime_error)"));
      const auto diags = build_error(where, plain);
      ASSERT_EQ(diags.size(), 1u);
      EXPECT_EQ(diags[0].id, std::string(where) == "constructor" ? "block.factory" : "block.failed");
      EXPECT_EQ(diags[0].pointer, "/blocks/1");
      EXPECT_GT(diags[0].line, 1) << "the line of the block in the file, initialize() included";
      EXPECT_NE(diags[0].message.find("block 'bad' (faulty)"), std::string::npos) << diags[0].message;
      const std::string detail = plain ? "not a std::exception" : "boom in " + std::string(where);
      EXPECT_NE(diags[0].message.find(detail), std::string::npos) << diags[0].message;
    }
  }
}

// Runs the faulty diagram for 1 s in steps of 0.1 s, which must stop with a RunError: its id
// and message, the time reached and the rows scope `s` kept.
struct Failure {
  std::string id, message;
  double t = 0.0;
  std::size_t rows = 0;
  long long steps = 0, major_steps = 0;
};
// Runs a diagram of the faulty registry for 1 s with `solver` in steps of at most `max_step`:
// the RunError it stopped with (id and message empty when it completed), the time reached and
// the rows its scope `s` kept.
Failure run_text(const std::string& text, const std::string& solver = "rk4", double max_step = 0.1, bool compiled = false) {
  const auto d = build_diagram(parse_diagram(text, "faulty.json"), faulty_registry());
  SimulationSettings s;
  s.t_end = 1.0;
  s.max_step = max_step;
  s.solver = solver;
  s.compiled = compiled;
  Simulator sim(*d, s);
  MemoryRecorder rec;
  sim.add_observer(&rec);
  Failure f;
  try {
    sim.run();
  } catch (const RunError& e) {
    f.id = e.id();
    f.message = e.what();
  }
  f.t = sim.context().t;
  f.rows = rec.trace("s").t.size();
  f.steps = sim.steps();
  f.major_steps = sim.major_steps();
  return f;
}
Failure run_to_failure(const std::string& where, bool plain) {
  const Failure f = run_text(diagram(where, plain));
  if (f.id.empty()) ADD_FAILURE() << where << ": no error";
  return f;
}

// Compiled mode (docs/compiled.md) calls the plugin's block through its interface from the
// generated code, between hits and at the ticks: every failure is the interpreted one, to the
// message, the time and the rows kept. (max_step 0.01: ten steps between the scope's hits.)
TEST(BlockFailure, CompiledModeFailsAsTheInterpretedLoopDoes) {
  for (bool plain : {false, true}) {
    for (const char* where : {"output", "derivatives", "update", "next_time_event"}) {
      SCOPED_TRACE(std::string(where) + (plain ? " (int)" : " (std::runtime_error)"));
      const Failure a = run_text(diagram(where, plain), "rk4", 0.01, false);
      const Failure b = run_text(diagram(where, plain), "rk4", 0.01, true);
      EXPECT_EQ(a.id, "run.block");
      EXPECT_EQ(b.id, a.id);
      EXPECT_EQ(b.message, a.message);
      EXPECT_EQ(b.t, a.t);
      EXPECT_EQ(b.rows, a.rows);
      EXPECT_EQ(b.steps, a.steps);
      EXPECT_EQ(b.major_steps, a.major_steps);
    }
  }
}

TEST(BlockFailure, WhileRunningItIsRunBlockWithTheCallAndTheTime) {
  for (bool plain : {false, true}) {
    for (const char* where : {"output", "derivatives", "update", "next_time_event"}) {
      SCOPED_TRACE(std::string(where) + (plain ? " (int)" : " (std::runtime_error)"));
      const Failure f = run_to_failure(where, plain);
      EXPECT_EQ(f.id, "run.block");
      const std::string& m = f.message;
      EXPECT_NE(m.find("block 'bad' (faulty) failed in " + std::string(where) + "()"), std::string::npos) << m;
      // outputs and updates at their major step; a stage of the step that starts at 0.4
      EXPECT_NE(m.find(std::string(where) == "derivatives" ? "() while integrating from t = 0.4 s: " : "() at t = 0.5 s: "),
                std::string::npos)
          << m;
      EXPECT_NE(m.find(plain ? "not a std::exception" : "boom in " + std::string(where)), std::string::npos) << m;
      // The steps before the failure are kept: rows at 0, 0.1, ..., 0.4 (t = 0.5's output()
      // throws; a stage of the step from 0.4 reaches 0.5; update() throws at the 0.5 step);
      // next_time_event(0.5) is asked after the step at 0.5 finished, so its row is there too.
      EXPECT_EQ(f.rows, std::string(where) == "next_time_event" ? 6u : 5u);
    }
  }
}

// A NaN from next_time_event would silently be no event: it is the block's error, named.
TEST(BlockFailure, ANanTimeEventIsRunBlock) {
  const Failure f = run_to_failure("nan_time_event", false);
  EXPECT_EQ(f.id, "run.block");
  EXPECT_NE(f.message.find("block 'bad' (faulty) failed in next_time_event() at t = 0.5 s: it returned NaN"),
            std::string::npos)
      << f.message;
}

// The NaN check of a step runs once its outputs are all computed, so a block downstream of an
// infinite output is called with it in that step. When that block throws (as a plugin that
// refuses a non-finite input would), the error is still the infinity's, named at its block:
// 1 / (t - 0.5) is infinite at 0.5, where `bad` also throws from its output().
TEST(BlockFailure, ABlockFailingDownstreamOfANanNamesTheNansBlock) {
  for (const double from : {0.5, 0.7}) {
    SCOPED_TRACE(from);
    const Failure f = run_text(R"({"blockflow": 1, "simulation": {"t_end": 1, "solver": "rk4", "max_step": 0.1},
      "blocks": [{"id": "t", "type": "clock"}, {"id": "half", "type": "constant", "params": {"value": 0.5}},
                 {"id": "shift", "type": "sum", "params": {"signs": "+-"}},
                 {"id": "hold", "type": "zero_order_hold", "params": {"period": 0.1}},
                 {"id": "inv", "type": "product", "params": {"ops": "/"}},
                 {"id": "bad", "type": "faulty", "params": {"where": "output", "from": )" +
                               std::to_string(from) + R"(}},
                 {"id": "s", "type": "scope", "params": {"period": 0.1}}],
      "connections": [{"from": "t.y", "to": "shift.u1"}, {"from": "half.y", "to": "shift.u2"},
                      {"from": "shift.y", "to": "hold.u"}, {"from": "hold.y", "to": "inv.u1"},
                      {"from": "inv.y", "to": "bad.u"}, {"from": "bad.y", "to": "s.u1"}]})");
    EXPECT_EQ(f.id, "run.nonfinite") << f.message;
    EXPECT_NE(f.message.find("block 'inv' (product) output y is infinite at t = 0.5 s"), std::string::npos) << f.message;
    EXPECT_EQ(f.rows, 5u);  // 0 ... 0.4
  }
}

// ... but only a value computed at that step before the block that threw: a block sorted after
// it still holds the value of the last solver stage, never checked (here 1 / (t - 0.375) at the
// Euler stage at t = 0.375, infinite; at 0.5 it would be 8). The failure is then `bad`'s own.
TEST(BlockFailure, AValueLeftByASolverStageIsNotBlamedForABlocksThrow) {
  for (const double from : {0.5, 2.0}) {
    SCOPED_TRACE(from);
    const Failure f = run_text(R"({"blockflow": 1, "simulation": {"t_end": 1, "solver": "euler", "max_step": 0.125},
      "blocks": [{"id": "k", "type": "constant", "params": {"value": 1}},
                 {"id": "bad", "type": "faulty", "params": {"where": "output", "from": )" +
                                   std::to_string(from) + R"(}},
                 {"id": "t", "type": "clock"}, {"id": "c", "type": "constant", "params": {"value": 0.375}},
                 {"id": "shift", "type": "sum", "params": {"signs": "+-"}},
                 {"id": "inv", "type": "product", "params": {"ops": "/"}},
                 {"id": "sat", "type": "saturation"}, {"id": "integ", "type": "integrator"},
                 {"id": "s", "type": "scope", "params": {"period": 0.25}}],
      "connections": [{"from": "k.y", "to": "bad.u"}, {"from": "t.y", "to": "shift.u1"}, {"from": "c.y", "to": "shift.u2"},
                      {"from": "shift.y", "to": "inv.u1"}, {"from": "inv.y", "to": "sat.u"},
                      {"from": "sat.y", "to": "integ.u"}, {"from": "bad.y", "to": "s.u1"}, {"from": "integ.y", "to": "s.u2"}]})",
                               "euler", 0.125);
    if (from > 1.0) {  // the stage's infinity never reaches a major step
      EXPECT_TRUE(f.id.empty()) << f.message;
      EXPECT_EQ(f.rows, 4u);  // 0, 0.25, 0.5, 0.75
      continue;
    }
    EXPECT_EQ(f.id, "run.block") << f.message;
    EXPECT_NE(f.message.find("block 'bad' (faulty) failed in output() at t = 0.5 s"), std::string::npos) << f.message;
    EXPECT_EQ(f.rows, 2u);  // 0, 0.25
  }
}

// Time events that creep by an ulp would make the run crawl for ever: after 1000 major steps in a
// row shorter than min_step it stops with run.stalled, naming the block; the rows up to then
// are kept (0 ... 0.5, recorded every 0.1 s).
TEST(BlockFailure, CreepingTimeEventsStallTheRunNamingTheBlock) {
  const Failure f = run_to_failure("creeping_time_event", false);
  EXPECT_EQ(f.id, "run.stalled");
  EXPECT_NE(f.message.find("the run stalls at t = 0.5"), std::string::npos) << f.message;
  EXPECT_NE(f.message.find("block 'bad' (faulty)'s next_time_event() set the last of them"), std::string::npos) << f.message;
  EXPECT_LT(f.t, 0.5 + 1e-12);
  EXPECT_EQ(f.rows, 6u);
}

TEST(BlockFailure, InReportMetricsItIsRunMetrics) {
  const Registry& registry = faulty_registry();
  const auto d = build_diagram(parse_diagram(diagram("report_metrics", true), "faulty.json"), registry);
  SimulationSettings s;
  s.t_end = 1.0;
  Simulator sim(*d, s);
  sim.run();
  try {
    (void)sim.metrics();
    FAIL() << "no error";
  } catch (const RunError& e) {
    EXPECT_EQ(e.id(), "run.metrics");
    EXPECT_NE(std::string(e.what()).find("block 'bad' (faulty) failed in report_metrics() at t = 1 s: "), std::string::npos)
        << e.what();
    EXPECT_EQ(std::string(e.what()).find("the run stops here"), std::string::npos) << e.what();  // it had ended
  }
  // Asked to, it leaves that block out and reports the rest (here: no other block has metrics).
  std::optional<RunError> failure;
  EXPECT_TRUE(sim.metrics(&failure).empty());
  ASSERT_TRUE(failure.has_value());
  EXPECT_EQ(failure->id(), "run.metrics");
}

// A block whose code reads a parameter with another accessor than its schema's type gets a
// ParamError naming the parameter (the builder puts it at /blocks/i/params/name), not the JSON
// library's type_error text.
TEST(BlockFailure, AParameterReadAsTheWrongTypeNamesTheParameter) {
  const Params p(nlohmann::json{{"a", "text"}, {"v", {1, 2}}, {"frac", 2.7}, {"big", 1e10}});
  for (const auto& read : std::vector<std::function<void()>>{[&] { (void)p.number("a"); }, [&] { (void)p.boolean("a"); },
                                                             [&] { (void)p.vector("a"); }, [&] { (void)p.string("v"); },
                                                             [&] { (void)p.integer("frac"); }, [&] { (void)p.integer("big"); }}) {
    try {
      read();
      ADD_FAILURE() << "no error";
    } catch (const ParamError& e) {
      EXPECT_EQ(e.id(), "param.type");
      EXPECT_NE(std::string(e.what()).find("the block's code reads parameter '" + e.param() + "' as"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(p.vector("v"), Eigen::Vector2d(1, 2));
  EXPECT_EQ(Params(nlohmann::json{{"n", -7.0}}).integer("n"), -7);
}

// A parameter the code reads but was not given (the schema does not declare it): the message
// blames the block type, not the diagram, which could not have given it.
TEST(BlockFailure, AParameterTheSchemaDoesNotDeclareIsTheCodesMistake) {
  try {
    (void)Params(nlohmann::json{{"a", 1}}).number("nosuch");
    ADD_FAILURE() << "no error";
  } catch (const ParamError& e) {
    EXPECT_EQ(e.id(), "param.missing");
    EXPECT_EQ(e.param(), "nosuch");
    EXPECT_NE(std::string(e.what()).find("the block's code reads parameter 'nosuch', which it was not given"),
              std::string::npos)
        << e.what();
  }
}

// Names a diagram must be able to write: type and parameter names and port names are
// identifiers, and a block's ports of one kind have distinct names.
class Ports : public Block {
 public:
  Ports(std::string a, std::string b) {
    add_output(std::move(a), 1);
    add_output(std::move(b), 1);
  }
  void output(const BlockContext&) const override {}
};

TEST(BlockFailure, NamesThatADiagramCouldNotWriteAreRefused) {
  Registry r;
  for (const char* bad : {"has space", "dot.ted", "1st", ""}) {
    BlockTypeInfo info;
    info.type = bad;
    info.factory = [](const BlockConfig&) { return std::unique_ptr<Block>(); };
    try {
      r.add(info);
      ADD_FAILURE() << "type \"" << bad << "\" accepted";
    } catch (const DiagramError& e) {
      EXPECT_TRUE(e.has("registry.invalid")) << e.what();
    }
  }
  BlockTypeInfo info;
  info.type = "fine";
  info.factory = [](const BlockConfig&) { return std::unique_ptr<Block>(); };
  info.params = {param("a.b", ParamType::Number)};
  EXPECT_THROW(r.add(info), DiagramError);

  try {
    Ports p("y.z", "w");
    ADD_FAILURE() << "port \"y.z\" accepted";
  } catch (const BlockError& e) {
    EXPECT_EQ(e.id(), "block.failed");
  }
  // Its connections are skipped, not reported again as naming a port of "y, y".
  class Sink : public Block {
   public:
    Sink() { add_input("u", 1); }
    void output(const BlockContext&) const override {}
  };
  DiagramBuilder b;
  b.add_block("twice", std::make_unique<Ports>("y", "y"), "/blocks/0");
  b.add_block("sink", std::make_unique<Sink>(), "/blocks/1");
  b.connect("twice", "sink.u", "/connections/0");
  try {
    b.build();
    ADD_FAILURE() << "two outputs named y accepted";
  } catch (const DiagramError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].id, "block.failed");
    EXPECT_EQ(e.diagnostics()[0].pointer, "/blocks/0");
    EXPECT_NE(e.diagnostics()[0].message.find("two outputs named 'y'"), std::string::npos) << e.what();
  }
}

// The command line, with the plugin: exit 2 for a block that fails while built, 3 for one that
// fails while running, with the finished rows committed and summary.json written — no abort.
class BlockFailureCli : public TempFolderTest {
 protected:
  // The diagram of `where` with the faulty plugin, in this test's folder.
  std::string faulty(const std::string& where) {
    std::string text = diagram(where, true);
    text.insert(text.find('{') + 1, R"("plugins": [")" + faulty_library() + R"("], )");
    return TempFolderTest::write(where + ".json", text);
  }
};

TEST_F(BlockFailureCli, TheCommandLineExitsTwoOrThreeAndKeepsTheRows) {
  const std::filesystem::path dir = dir_;
  const auto write = [&](const std::string& where) { return faulty(where); };
  std::string out;
  EXPECT_EQ(run_cli("run " + write("constructor") + " --out " + (dir / "c").string(), &out), 2) << out;
  EXPECT_NE(out.find("error[block.factory] /blocks/1"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir / "c"));
  EXPECT_EQ(run_cli("validate " + write("initialize"), &out), 2) << out;
  EXPECT_NE(out.find("error[block.failed] /blocks/1"), std::string::npos) << out;
  EXPECT_EQ(run_cli("run " + write("output") + " --out " + (dir / "o").string(), &out), 3) << out;
  EXPECT_NE(out.find("error[run.block] block 'bad' (faulty) failed in output() at t = 0.5 s"), std::string::npos) << out;
  std::ifstream csv(dir / "o" / "s.csv");
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 1 + 5);  // the header and the rows at 0 ... 0.4
  EXPECT_TRUE(std::filesystem::exists(dir / "o" / "summary.json"));
  // sweep: a run whose block fails in report_metrics() is a failed run (exit 3), not a completed one
  EXPECT_EQ(run_cli("sweep " + write("report_metrics") + " --json --values bad.from=0", &out), 3) << out;
  const auto sweep = nlohmann::json::parse(out.substr(out.find('{')));
  EXPECT_FALSE(sweep["runs"][0]["completed"].get<bool>()) << out;
  EXPECT_NE(sweep["runs"][0]["error"].get<std::string>().find("error[run.metrics]"), std::string::npos) << out;
}

// A block whose report_metrics() throws loses its own metrics, not the other blocks': in run's
// summary.json and in sweep's row alike, and run's last line says the run completed.
TEST_F(BlockFailureCli, AFailingMetricLosesOnlyItsBlocksMetrics) {
  std::string text = faulty("report_metrics");
  std::ifstream in(text);
  std::string d((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // r = 1, y = 1 - 0.5 = 0.5 at every hit: MSE% = 100 * 0.25 / 1 = 25
  d.replace(d.find(R"({"id": "s", "type": "scope")"), 0, R"({"id": "half", "type": "constant", "params": {"value": 0.5}},
               {"id": "m", "type": "mse", "params": {"period": 0.1}},
               )");
  d.replace(d.find(R"({"from": "bad.y")"), 0, R"({"from": "k.y", "to": "m.reference"}, {"from": "half.y", "to": "m.output"},
               )");
  const std::string file = TempFolderTest::write("metrics.json", d);
  std::string out;
  EXPECT_EQ(run_cli("run " + file + " --out " + (dir_ / "r").string(), &out), 3) << out;
  EXPECT_NE(out.find("the run completed and its CSV files are in"), std::string::npos) << out;
  EXPECT_EQ(out.find("did not complete"), std::string::npos) << out;
  std::ifstream summary_file(dir_ / "r" / "summary.json");
  const auto summary = nlohmann::json::parse(summary_file);
  EXPECT_TRUE(summary["completed"].get<bool>());
  EXPECT_DOUBLE_EQ(summary["metrics"]["m"].get<double>(), 25.0);
  EXPECT_EQ(run_cli("sweep " + file + " --json --values bad.from=0,0.5", &out), 3) << out;
  const auto sweep = nlohmann::json::parse(out.substr(out.find('{')));
  for (const auto& row : sweep["runs"]) {
    EXPECT_FALSE(row["completed"].get<bool>()) << out;
    EXPECT_DOUBLE_EQ(row["metrics"]["m"].get<double>(), 25.0) << out;
  }
}

}  // namespace
}  // namespace blockflow::testing
