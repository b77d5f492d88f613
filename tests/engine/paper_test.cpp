// The paper's two schemes, diagrams/fig1_direct.json and diagrams/fig2_indirect.json, against
// tests/data/reference_seed0.json: an independent implementation of SPEC.md, run from the same
// initial weights, for its 700 recorded steps (t = 0 ... 6.99 s, both signs of r and y).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "blockflow/diagram_builder.h"
#include "blockflow/diagram_spec.h"
#include "support/test_util.h"

namespace blockflow::testing {
namespace {

const std::string kSource = BLOCKFLOW_SOURCE_DIR;
const std::string kReference = kSource + "/tests/data/reference_seed0.json";

nlohmann::json reference() {
  std::ifstream in(kReference);
  return nlohmann::json::parse(in);
}

struct SchemeRun {
  std::unique_ptr<Diagram> diagram;
  MemoryRecorder rec;
};

// Loads a diagram of diagrams/ with the reference's initial weights for its networks.
SchemeRun run_with_reference_weights(const std::string& file, const std::map<std::string, std::string>& weights,
                               double t_end) {
  LoadOptions opt;
  for (const auto& [block, pointer] : weights)
    opt.overrides.push_back({block + ".initial_weights", kReference + "#" + pointer});
  opt.t_end = t_end;
  DiagramSpec spec = load_diagram_file(kSource + "/diagrams/" + file, opt);
  SchemeRun r;
  r.diagram = build_diagram(spec, builtin_registry());
  Simulator sim(*r.diagram, spec.simulation);
  sim.add_observer(&r.rec);
  sim.run();
  return r;
}

void expect_matches(const nlohmann::json& steps, const std::map<std::string, std::vector<double>>& ours) {
  for (const auto& [name, values] : ours) {
    ASSERT_GE(values.size(), steps.size()) << name;
    double worst = 0.0;
    std::size_t at = 0;
    for (std::size_t k = 0; k < steps.size(); ++k) {
      ASSERT_EQ(steps[k]["k"].get<std::size_t>(), k);
      const double e = std::fabs(values[k] - steps[k][name].get<double>());
      if (e > worst) worst = e, at = k;
    }
    EXPECT_LT(worst, 1e-9) << name << ": largest difference " << worst << " at step " << at;
    std::printf("  %-6s largest difference from the reference %.2g (step %zu)\n", name.c_str(), worst, at);  // docs/paper.md quotes these
  }
}

TEST(Paper, DirectSchemeMatchesTheReferenceStepByStep) {
  const auto ref = reference()["direct"];
  ASSERT_EQ(ref["first_steps"].size(), 700u);
  const SchemeRun r = run_with_reference_weights("fig1_direct.json",
                                           {{"id1", "/direct/init/ID/0"}, {"id2", "/direct/init/ID/1"},
                                            {"fb1", "/direct/init/FB/0"}, {"fb2", "/direct/init/FB/1"},
                                            {"ff1", "/direct/init/FF/0"}, {"ff2", "/direct/init/FF/1"}},
                                           7.0);
  const auto& tr = r.rec.trace("tracking");
  const auto& id = r.rec.trace("identifiers");
  const auto& ct = r.rec.trace("controllers");
  ASSERT_EQ(tr.t.size(), 700u);
  expect_matches(ref["first_steps"], {{"y", tr.column("y")},
                                      {"u", tr.column("u")},
                                      {"yhat1", id.column("yhat1")},
                                      {"yhat2", id.column("yhat2")},
                                      {"nfb", ct.column("nfb")},
                                      {"nff", ct.column("nff")}});
}

TEST(Paper, IndirectSchemeMatchesTheReferenceStepByStep) {
  const auto ref = reference()["indirect"];
  ASSERT_EQ(ref["first_steps"].size(), 700u);
  const SchemeRun r = run_with_reference_weights(
      "fig2_indirect.json", {{"id1", "/indirect/init/ID/0"}, {"id2", "/indirect/init/ID/1"}}, 7.0);
  const auto& tr = r.rec.trace("tracking");
  const auto& id = r.rec.trace("identifiers");
  expect_matches(ref["first_steps"], {{"y", tr.column("y")},
                                      {"u", tr.column("u")},
                                      {"yhat1", id.column("yhat1")},
                                      {"yhat2", id.column("yhat2")},
                                      {"g", id.column("g")}});
}

// Eq. (4): |J_i| < 1 for every network after every update of a whole 500 s direct run. The
// first N values of each network block's discrete state are its J (blocks/neural/rtnn.h).
TEST(Paper, EveryNetworksJStaysInsideTheUnitCircleFor500Seconds) {
  DiagramSpec spec = load_diagram_file(kSource + "/diagrams/fig1_direct.json");
  auto d = build_diagram(spec, builtin_registry());
  Simulator sim(*d, spec.simulation);
  std::vector<int> nets;
  for (int b = 0; b < d->num_blocks(); ++b) {
    const std::string& t = d->block(b).type();
    if (t == "rtnn_identifier" || t == "fb_controller" || t == "ff_controller") nets.push_back(b);
  }
  ASSERT_EQ(nets.size(), 6u);
  double largest = 0.0;
  for (long long k = 1; k <= 50000; ++k) {
    sim.advance_to(0.01 * static_cast<double>(k));
    const Eigen::VectorXd& xd = sim.context().xd;
    for (int b : nets)
      for (int n = 0; n < 5; ++n) {
        const double j = std::fabs(xd[d->layout(b).xd_offset + n]);
        largest = std::max(largest, j);
        ASSERT_LE(j, 0.999) << d->block(b).id() << " J[" << n << "] at t = " << 0.01 * k;
      }
  }
  EXPECT_EQ(sim.context().t, 500.0);
  // The identifiers start at J ~ U(0.9, 0.999): the bound is where the projection works.
  EXPECT_GT(largest, 0.99);
}

}  // namespace
}  // namespace blockflow::testing

namespace blockflow::testing {
namespace {

MemoryRecorder::Trace run_fig1(int seed) {
  LoadOptions opt;
  opt.overrides.push_back({"seed", seed});
  opt.t_end = 20.0;
  DiagramSpec spec = load_diagram_file(std::string(BLOCKFLOW_SOURCE_DIR) + "/diagrams/fig1_direct.json", opt);
  auto d = build_diagram(spec, builtin_registry());
  Simulator sim(*d, spec.simulation);
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  return rec.trace("tracking");
}

// The same diagram and seed: bit-identical; another seed: other initial weights, another run.
TEST(Paper, SameSeedIsBitIdenticalAndAnotherSeedIsNot) {
  const auto a = run_fig1(3), b = run_fig1(3), c = run_fig1(4);
  ASSERT_EQ(a.rows.size(), 2000u);
  EXPECT_EQ(a.rows, b.rows);
  EXPECT_NE(a.rows, c.rows);
}

}  // namespace
}  // namespace blockflow::testing
