// Compiled mode (docs/compiled.md): the same numbers as the interpreted loop, to the bit, for
// every diagram in diagrams/ and for blocks with and without code of their own; the same errors;
// a compiler that cannot run is run.compile, before anything runs.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <utility>

#include "blockflow/diagram_builder.h"
#include "blockflow/diagram_spec.h"
#include "blockflow/plugin_loader.h"
#include "blockflow/registry.h"
#include "blockflow/simulator.h"
#include "support/test_util.h"

namespace bf = blockflow;
namespace fs = std::filesystem;

namespace {

struct ModeRun {
  bf::MemoryRecorder rec;
  bf::Context ctx;
  long long steps = 0, major_steps = 0;
  std::string error;
  bf::Simulator::CompiledInfo info;
};

ModeRun run(const bf::Diagram& d, bf::SimulationSettings s, bool compiled) {
  s.compiled = compiled;
  ModeRun r;
  bf::Simulator sim(d, s);
  sim.add_observer(&r.rec);
  try {
    sim.run();
  } catch (const bf::RunError& e) {
    r.error = e.format();
  }
  r.ctx = sim.context();
  r.steps = sim.steps();
  r.major_steps = sim.major_steps();
  r.info = sim.compiled_info();
  return r;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

bool same_bits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() && (a.size() == 0 || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

void expect_same(const ModeRun& interpreted, const ModeRun& compiled) {
  EXPECT_EQ(compiled.error, interpreted.error);
  EXPECT_EQ(compiled.steps, interpreted.steps);
  EXPECT_EQ(compiled.major_steps, interpreted.major_steps);
  EXPECT_EQ(compiled.ctx.t, interpreted.ctx.t);
  EXPECT_TRUE(same_bits(compiled.ctx.x, interpreted.ctx.x));
  EXPECT_TRUE(same_bits(compiled.ctx.xd, interpreted.ctx.xd));
  EXPECT_TRUE(same_bits(compiled.ctx.signals, interpreted.ctx.signals));
  ASSERT_EQ(compiled.rec.traces().size(), interpreted.rec.traces().size());
  for (std::size_t i = 0; i < interpreted.rec.traces().size(); ++i) {
    const auto& a = interpreted.rec.traces()[i];
    const auto& b = compiled.rec.traces()[i];
    SCOPED_TRACE(a.id);
    EXPECT_TRUE(same_bits(b.t, a.t));
    ASSERT_EQ(b.rows.size(), a.rows.size());
    for (std::size_t k = 0; k < a.rows.size(); ++k)
      if (!same_bits(b.rows[k], a.rows[k])) {
        ADD_FAILURE() << "row " << k << " (t = " << a.t[k] << ") differs";
        break;
      }
  }
}

// Both modes on one diagram given as text; the compiled run's info and error.
std::pair<bf::Simulator::CompiledInfo, std::string> compare_json(const std::string& text) {
  const auto d = bf::testing::build_json(text);
  const bf::DiagramSpec spec = bf::parse_diagram(text, "test");
  const ModeRun a = run(*d, spec.simulation, false);
  const ModeRun b = run(*d, spec.simulation, true);
  EXPECT_FALSE(a.info.on);
  EXPECT_TRUE(b.info.on);
  expect_same(a, b);
  return {b.info, b.error};
}

}  // namespace

TEST(Compiled, every_diagram_gives_the_interpreted_numbers_to_the_bit) {
  std::vector<fs::path> files;
  const fs::path root = fs::path(BLOCKFLOW_SOURCE_DIR) / "diagrams";
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator(); ++it) {
    if (it->is_directory() && it->path().filename() == "expected") {
      it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file() && it->path().extension() == ".json") files.push_back(it->path());
  }
  ASSERT_GE(files.size(), 9u);
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.string());
    bf::Registry registry;
    bf::register_builtin_blocks(registry);
    bf::PluginLoader loader(registry);
    const bf::DiagramSpec spec = bf::load_diagram_file(file, {});
    bf::Diagnostics problems;
    for (const auto& p : spec.plugins) loader.load(p, problems);
    problems.throw_if_any();
    const auto d = bf::build_diagram(spec, registry);
    const ModeRun a = run(*d, spec.simulation, false);
    const ModeRun b = run(*d, spec.simulation, true);
    EXPECT_TRUE(a.error.empty()) << a.error;
    expect_same(a, b);
  }
}

// The plant of the paper's Fig. 1 is the blocks' own code, nothing through the interface.
TEST(Compiled, the_paper_plant_is_compiled_whole) {
  const auto spec = bf::load_diagram_file(fs::path(BLOCKFLOW_SOURCE_DIR) / "diagrams/fig1_direct.json", {});
  const auto d = bf::build_diagram(spec, bf::testing::builtin_registry());
  bf::SimulationSettings s = spec.simulation;
  s.compiled = true;
  bf::Simulator sim(*d, s);
  EXPECT_TRUE(sim.compiled_info().on);
  EXPECT_GT(sim.compiled_info().between_own, 0);
  EXPECT_EQ(sim.compiled_info().between_interface, 0);
  // At a tick: 37 outputs and 10 updates (six networks, three mse, the backlash), all the
  // blocks' own code but the two fuzzifiers' outputs, which go through their interface.
  EXPECT_EQ(sim.compiled_info().tick_own + sim.compiled_info().tick_interface, 37 + 10);
  EXPECT_EQ(sim.compiled_info().tick_interface, 2);
}

// A continuous loop through blocks with code (sum, gain, integrator, saturation) and without
// (transfer_function, state_space: called through the Block interface at every stage and major
// step), with a continuous scope recording between hits; rk4 and euler.
TEST(Compiled, blocks_without_code_of_their_own_run_through_their_interface) {
  for (const char* solver : {"rk4", "euler"}) {
    SCOPED_TRACE(solver);
    const std::string text = std::string(R"({"blockflow": 1, "name": "mixed",
      "simulation": {"t_end": 2.0, "max_step": 0.01, "solver": ")") + solver + R"("},
      "blocks": [{"id": "r", "type": "step", "params": {"time": 0.25, "after": 1.5}},
                 {"id": "e", "type": "sum", "params": {"signs": "+-"}},
                 {"id": "k", "type": "gain", "params": {"k": 3.0}},
                 {"id": "lim", "type": "saturation", "params": {"lower": -2, "upper": 2}},
                 {"id": "tf", "type": "transfer_function", "params": {"num": [1], "den": [0.2, 1]}},
                 {"id": "ss", "type": "state_space", "params": {"A": [[0, 1], [-4, -0.8]], "B": [[0], [4]], "C": [[1, 0]], "D": [[0]]}},
                 {"id": "int", "type": "integrator"},
                 {"id": "sc", "type": "scope"}],
      "connections": [{"from": "r.y", "to": "e.u1"}, {"from": "ss.y", "to": "e.u2"},
                      {"from": "e.y", "to": "k.u"}, {"from": "k.y", "to": "lim.u"},
                      {"from": "lim.y", "to": "tf.u"}, {"from": "tf.y", "to": "ss.u"},
                      {"from": "ss.y", "to": "int.u"},
                      {"from": "ss.y", "to": "sc.u1"}, {"from": "int.y", "to": "sc.u2"}]})";
    const auto [info, error] = compare_json(text);
    EXPECT_EQ(error, "");
    EXPECT_GT(info.between_own, 0);
    EXPECT_GT(info.between_interface, 0);
  }
}

// A state that overflows between hits: the same run.nonfinite, at the same step, in both modes.
TEST(Compiled, a_state_that_overflows_is_reported_as_interpreted) {
  const std::string error = compare_json(R"({"blockflow": 1, "name": "overflow", "simulation": {"t_end": 10.0, "max_step": 0.01},
    "blocks": [{"id": "hold", "type": "zero_order_hold", "params": {"period": 1.0}},
               {"id": "one", "type": "constant", "params": {"value": 1}},
               {"id": "int", "type": "integrator", "params": {"initial": [1]}},
               {"id": "k", "type": "gain", "params": {"k": 1e4}},
               {"id": "sc", "type": "scope", "params": {"period": 1.0}}],
    "connections": [{"from": "one.y", "to": "hold.u"}, {"from": "int.y", "to": "k.u"}, {"from": "k.y", "to": "int.u"},
                    {"from": "hold.y", "to": "sc.u1"}, {"from": "int.y", "to": "sc.u2"}]})").second;
  EXPECT_NE(error.find("error[run.nonfinite] block 'int' (integrator) state 0 became infinite"), std::string::npos) << error;
}

// An output that overflows between hits while the state is finite: the block is named.
TEST(Compiled, an_output_that_overflows_between_hits_is_reported_as_interpreted) {
  const std::string error = compare_json(R"({"blockflow": 1, "name": "big_gain", "simulation": {"t_end": 1.0, "max_step": 0.01},
    "blocks": [{"id": "one", "type": "constant", "params": {"value": 1}},
               {"id": "int", "type": "integrator"},
               {"id": "k", "type": "gain", "params": {"k": 1e308}},
               {"id": "k2", "type": "gain", "params": {"k": 10}},
               {"id": "sc", "type": "scope"}],
    "connections": [{"from": "one.y", "to": "int.u"}, {"from": "int.y", "to": "k.u"}, {"from": "k.y", "to": "k2.u"},
                    {"from": "k2.y", "to": "sc.u1"}]})").second;
  EXPECT_NE(error.find("error[run.nonfinite] block 'k2' (gain) output y is infinite"), std::string::npos) << error;
}

// The motor's own code finds a miswired engagement; its method then throws its message.
TEST(Compiled, a_block_error_found_by_compiled_code_is_the_block_s_own_message) {
  const std::string error = compare_json(R"({"blockflow": 1, "name": "miswired", "simulation": {"t_end": 1.0, "max_step": 0.01},
    "blocks": [{"id": "v", "type": "constant", "params": {"value": 10}},
               {"id": "s", "type": "step", "params": {"time": 0.5, "after": 0.5}},
               {"id": "m", "type": "dc_motor", "params": {"TL": 1.0}},
               {"id": "sc", "type": "scope", "params": {"period": 0.1}}],
    "connections": [{"from": "v.y", "to": "m.voltage"}, {"from": "s.y", "to": "m.engagement"},
                    {"from": "m.omega", "to": "sc.u1"}]})").second;
  EXPECT_NE(error.find("block 'm' (dc_motor) failed in derivatives() while integrating from t = 0.5 s: its engagement "
                       "input is 0.5"),
            std::string::npos)
      << error;
}

// An output that is infinite at a tick (1 / (t - 0.5) at t = 0.5), found by the tick's one check:
// the first such block is named, as interpreted, and the rows before it are kept.
TEST(Compiled, an_output_that_overflows_at_a_tick_is_reported_as_interpreted) {
  std::string text = bf::testing::kInfiniteAtHalf;
  text.replace(text.find("\"t_end\": 1.0"), 12, "\"t_end\": 1.0, \"max_step\": 0.01");
  const std::string error = compare_json(text).second;
  EXPECT_NE(error.find("error[run.nonfinite] block 'inv' (product) output y is infinite at t = 0.5 s"), std::string::npos)
      << error;
}

// A diagram of discrete blocks only: no steps between hits, every tick compiled.
TEST(Compiled, a_discrete_diagram_runs_its_ticks_compiled) {
  const auto [info, error] = compare_json(R"({"blockflow": 1, "name": "counter", "simulation": {"t_end": 1.0},
    "blocks": [{"id": "one", "type": "constant", "params": {"value": 0.25}},
               {"id": "acc", "type": "sum", "params": {"signs": "++"}},
               {"id": "z", "type": "unit_delay", "params": {"period": 0.01, "initial": [0.5]}},
               {"id": "sq", "type": "product", "params": {"ops": "**"}},
               {"id": "sc", "type": "scope", "params": {"period": 0.01}}],
    "connections": [{"from": "one.y", "to": "acc.u1"}, {"from": "z.y", "to": "acc.u2"}, {"from": "acc.y", "to": "z.u"},
                    {"from": "z.y", "to": "sq.u1"}, {"from": "z.y", "to": "sq.u2"}, {"from": "sq.y", "to": "sc.u1"}]})");
  EXPECT_EQ(error, "");
  EXPECT_EQ(info.between_own + info.between_interface, 0);
  EXPECT_GT(info.tick_own, 0);
  EXPECT_EQ(info.tick_interface, 0);
}

// What an observer sees at each record, and does: the Context (time, tick, state), the step
// counts, the progress callback; one that halves the motor's current once, and one that asks
// the run to stop. Both modes, line for line. A continuous scope records at every step between
// the ticks, a 0.01 s one at the ticks.
struct Watcher : bf::Observer {
  bf::Simulator* sim = nullptr;
  double mutate_at = -1.0;
  long long stop_after = -1, records = 0;
  std::vector<std::string> lines;
  void on_record(int r, double t, std::span<const double> row) override {
    const bf::Context& c = sim->context();
    std::ostringstream o;
    o.precision(17);
    o << r << " " << t << " " << c.t << " " << c.at_tick << " " << c.tick << " " << sim->steps() << " "
      << sim->major_steps() << " |";
    for (int i = 0; i < c.x.size(); ++i) o << " " << c.x[i];
    for (double v : row) o << " " << v;
    lines.push_back(o.str());
    if (mutate_at >= 0.0 && t >= mutate_at) {
      sim->mutable_context().x[0] *= 0.5;
      mutate_at = -1.0;
    }
    if (stop_after >= 0 && ++records >= stop_after) sim->request_stop();
  }
};

std::vector<std::string> watch(bool compiled, double mutate_at, long long stop_after) {
  const auto d = bf::testing::build_json(R"({"blockflow": 1, "name": "watched",
    "simulation": {"t_end": 5.0, "max_step": 0.001},
    "blocks": [{"id": "v", "type": "sine", "params": {"amplitude": 20, "frequency": 2}},
               {"id": "hold", "type": "zero_order_hold", "params": {"period": 0.01}},
               {"id": "m", "type": "dc_motor"}, {"id": "g", "type": "backlash"},
               {"id": "fast", "type": "scope"}, {"id": "slow", "type": "scope", "params": {"period": 0.01}}],
    "connections": [{"from": "v.y", "to": "hold.u"}, {"from": "hold.y", "to": "m.voltage"}, {"from": "m.theta", "to": "g.u"},
                    {"from": "g.y", "to": "fast.u1"}, {"from": "m.current", "to": "slow.u1"}]})");
  bf::SimulationSettings s;
  s.t_end = 5.0;
  s.max_step = 0.001;
  s.compiled = compiled;
  bf::Simulator sim(*d, s);
  Watcher w;
  w.sim = &sim;
  w.mutate_at = mutate_at;
  w.stop_after = stop_after;
  sim.add_observer(&w);
  sim.set_progress_callback([&](double t) {
    std::ostringstream o;
    o.precision(17);
    o << "progress " << t << " " << sim.major_steps();
    w.lines.push_back(o.str());
  });
  sim.advance_to(0.0123);  // in pieces, one ending inside an interval
  sim.advance_to(2.5);
  sim.run();
  std::ostringstream o;
  o << "end " << sim.context().t << " " << sim.steps() << " " << sim.major_steps() << " " << sim.stopped();
  w.lines.push_back(o.str());
  return w.lines;
}

TEST(Compiled, observers_see_and_do_what_they_do_interpreted) {
  for (const auto& [mutate_at, stop_after] : {std::pair<double, long long>{-1.0, -1}, {0.1234, -1}, {-1.0, 777}}) {
    SCOPED_TRACE("mutate at " + std::to_string(mutate_at) + ", stop after " + std::to_string(stop_after) + " records");
    const auto a = watch(false, mutate_at, stop_after);
    const auto b = watch(true, mutate_at, stop_after);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_GT(a.size(), stop_after < 0 ? 5000u : 700u);
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(b[i], a[i]) << "line " << i;
  }
}

TEST(Compiled, dopri45_is_refused_at_simulation_compiled) {
  const auto d = bf::testing::build_json(bf::testing::kGainMse);
  bf::SimulationSettings s;
  s.solver = "dopri45";
  s.compiled = true;
  try {
    bf::Simulator sim(*d, s);
    FAIL() << "accepted";
  } catch (const bf::DiagramError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u);
    EXPECT_EQ(e.diagnostics()[0].pointer, "/simulation/compiled");
  }
}

TEST(Compiled, the_loader_wants_a_boolean) {
  const auto problems = bf::testing::rejection(R"({"blockflow": 1, "name": "x", "simulation": {"t_end": 1, "compiled": "yes"},
    "blocks": [{"id": "c", "type": "constant"}], "connections": []})");
  ASSERT_EQ(problems.size(), 1u);
  EXPECT_EQ(problems[0].pointer, "/simulation/compiled");
}

// A compiler that cannot be run: run.compile from the constructor, nothing run. (A diagram no
// other test compiles: the process keeps what it compiled.)
TEST(Compiled, a_compiler_that_cannot_run_is_run_compile) {
  const auto d = bf::testing::build_json(R"({"blockflow": 1, "name": "lag", "simulation": {"t_end": 1.0, "max_step": 0.01},
    "blocks": [{"id": "one", "type": "constant", "params": {"value": 1}},
               {"id": "int", "type": "integrator", "params": {"initial": [0.123456]}},
               {"id": "k", "type": "gain", "params": {"k": -0.987654}},
               {"id": "e", "type": "sum", "params": {"signs": "++"}}],
    "connections": [{"from": "one.y", "to": "e.u1"}, {"from": "k.y", "to": "e.u2"},
                    {"from": "e.y", "to": "int.u"}, {"from": "int.y", "to": "k.u"}]})");
  bf::SimulationSettings s;
  s.t_end = 1.0;
  s.max_step = 0.01;
  s.compiled = true;
  ::setenv("BLOCKFLOW_CXX", "/nonexistent/c++", 1);
  try {
    bf::Simulator sim(*d, s);
    ADD_FAILURE() << "compiled without a compiler";
  } catch (const bf::RunError& e) {
    EXPECT_EQ(e.id(), "run.compile");
    EXPECT_NE(std::string(e.what()).find("/nonexistent/c++"), std::string::npos) << e.what();
  }
  ::unsetenv("BLOCKFLOW_CXX");
}
