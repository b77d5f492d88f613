// The neural blocks run a copy of their arithmetic compiled for the network's size when there is
// one (blocks/neural/rtnn_kernels.h). That copy must compute exactly what the generic one does:
// these tests run both side by side in one diagram, on the same signals, and compare every
// recorded value to the bit, for every specialised size and for the paper's Fig. 1 and Fig. 2.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "blockflow/diagram_builder.h"
#include "neural/rtnn_controller.h"
#include "neural/rtnn_identifier.h"
#include "neural/rtnn_kernels.h"
#include "support/test_util.h"

namespace blockflow::testing {
namespace {

// The built-in blocks, and <type>_generic for each network block: the same type forced to run
// the generic copy.
const Registry& registry_with_generic_copies() {
  static const Registry* registry = [] {
    auto* r = new Registry();
    register_builtin_blocks(*r);
    const auto add = [&](const std::string& type, BlockFactory factory) {
      BlockTypeInfo info = *r->find(type);
      info.type = type + "_generic";
      info.factory = std::move(factory);
      r->add(std::move(info));
    };
    add("rtnn_identifier", [](const BlockConfig& c) -> std::unique_ptr<Block> {
      return std::make_unique<blocks::RtnnIdentifier>(c, false);
    });
    add("fb_controller", [](const BlockConfig& c) -> std::unique_ptr<Block> {
      return std::make_unique<blocks::RtnnController>(c, -1.0, false);
    });
    add("ff_controller", [](const BlockConfig& c) -> std::unique_ptr<Block> {
      return std::make_unique<blocks::RtnnController>(c, +1.0, false);
    });
    return r;
  }();
  return *registry;
}

struct Ran {
  std::unique_ptr<Diagram> diagram;
  MemoryRecorder recorder;
  Context initial, final;
};

Ran run_with(const nlohmann::json& doc) {
  LoadOptions o;
  o.defer_errors = true;
  const DiagramSpec spec = parse_diagram(doc.dump(), "test.json", o);
  Ran r;
  r.diagram = build_diagram(spec, registry_with_generic_copies());
  r.initial = r.diagram->make_context();
  Simulator sim(*r.diagram, spec.simulation);
  sim.add_observer(&r.recorder);
  sim.run();
  r.final = sim.context();
  return r;
}

bool is_network_type(const std::string& t) {
  return t == "rtnn_identifier" || t == "fb_controller" || t == "ff_controller";
}

// Every network block of `doc` in its generic copy.
nlohmann::json generic_copy(nlohmann::json doc) {
  for (auto& b : doc["blocks"])
    if (is_network_type(b["type"].get<std::string>())) b["type"] = b["type"].get<std::string>() + "_generic";
  return doc;
}

// How many of the diagram's network blocks run a specialised copy.
int specialised_blocks(const Diagram& d) {
  int n = 0;
  for (int b = 0; b < d.num_blocks(); ++b) {
    if (const auto* i = dynamic_cast<const blocks::RtnnIdentifier*>(&d.block(b))) n += i->specialised();
    if (const auto* c = dynamic_cast<const blocks::RtnnController*>(&d.block(b))) n += c->specialised();
  }
  return n;
}

void expect_same_records(const Ran& a, const Ran& b) {
  ASSERT_EQ(a.recorder.traces().size(), b.recorder.traces().size());
  for (std::size_t i = 0; i < a.recorder.traces().size(); ++i) {
    const auto& x = a.recorder.traces()[i];
    const auto& y = b.recorder.traces()[i];
    ASSERT_EQ(x.rows.size(), y.rows.size()) << x.id;
    ASSERT_GT(x.rows.size(), 10u) << x.id;
    for (std::size_t r = 0; r < x.rows.size(); ++r)
      for (std::size_t c = 0; c < x.columns.size(); ++c)
        ASSERT_EQ(x.rows[r][c], y.rows[r][c]) << x.id << "." << x.columns[c] << " at t = " << x.t[r];
  }
}

TEST(RtnnKernels, TheSpecialisedSizesAreLEqualsOneNUpToEightAndMOneOrN) {
  using blocks::rtnn::Shape;
  using blocks::rtnn::specialised;
  EXPECT_TRUE(specialised(Shape{1, 5, 1}));
  EXPECT_TRUE(specialised(Shape{5, 5, 1}));
  EXPECT_TRUE(specialised(Shape{1, 1, 1}));
  EXPECT_TRUE(specialised(Shape{8, 8, 1}));
  EXPECT_FALSE(specialised(Shape{1, 9, 1}));
  EXPECT_FALSE(specialised(Shape{2, 5, 1}));
  EXPECT_FALSE(specialised(Shape{1, 5, 2}));
}

// An identifier of N states driven by a sine and learning a second one, under a fuzzy weight
// that switches its learning off half of the time; a feedback controller fed its state (M = N)
// and a feedforward one fed the sine (M = 1), learning from the identifier's error; each block
// twice, specialised and generic, on the same inputs. With the g and vf outputs recorded too.
nlohmann::json side_by_side(int N) {
  nlohmann::json blocks = nlohmann::json::array(), conns = nlohmann::json::array();
  blocks.push_back({{"id", "u"}, {"type", "sine"}, {"params", {{"amplitude", 0.8}, {"frequency", 3.0}, {"period", 0.01}}}});
  blocks.push_back({{"id", "target"}, {"type", "sine"}, {"params", {{"amplitude", 0.5}, {"frequency", 1.3}, {"period", 0.01}}}});
  blocks.push_back({{"id", "gate"}, {"type", "sine"}, {"params", {{"amplitude", 1.0}, {"frequency", 0.7}, {"period", 0.01}}}});
  blocks.push_back({{"id", "w"}, {"type", "saturation"}, {"params", {{"lower", 0.0}, {"upper", 1.0}}}});
  conns.push_back({{"from", "gate.y"}, {"to", "w.u"}});
  nlohmann::json log = nlohmann::json::array();
  int port = 0;
  const auto record = [&](const std::string& from) {
    conns.push_back({{"from", from}, {"to", "log.u" + std::to_string(++port)}});
  };
  for (const std::string suffix : {"", "_generic"}) {
    const std::string id = "id" + suffix, fb = "fb" + suffix, ff = "ff" + suffix, e = "e" + suffix;
    const nlohmann::json net = {{"N", N}, {"eta", 0.05}, {"alpha", 0.3}, {"seed", 11}, {"period", 0.01}};
    nlohmann::json p = net;
    p["M"] = 1;
    p["stream"] = "id";
    blocks.push_back({{"id", id}, {"type", "rtnn_identifier" + suffix}, {"params", p}});
    p = net;
    p["M"] = N;
    p["stream"] = "fb";
    blocks.push_back({{"id", fb}, {"type", "fb_controller" + suffix}, {"params", p}});
    p["M"] = 1;
    p["stream"] = "ff";
    blocks.push_back({{"id", ff}, {"type", "ff_controller" + suffix}, {"params", p}});
    blocks.push_back({{"id", e}, {"type", "sum"}, {"params", {{"signs", "+-"}}}});
    conns.push_back({{"from", "u.y"}, {"to", id + ".u"}});
    conns.push_back({{"from", "target.y"}, {"to", id + ".target"}});
    conns.push_back({{"from", "w.y"}, {"to", id + ".learn"}});
    conns.push_back({{"from", "target.y"}, {"to", e + ".u1"}});
    conns.push_back({{"from", id + ".y"}, {"to", e + ".u2"}});
    conns.push_back({{"from", id + ".x"}, {"to", fb + ".u"}});
    conns.push_back({{"from", e + ".y"}, {"to", fb + ".error"}});
    conns.push_back({{"from", "w.y"}, {"to", fb + ".learn"}});
    conns.push_back({{"from", "u.y"}, {"to", ff + ".u"}});
    conns.push_back({{"from", e + ".y"}, {"to", ff + ".error"}});
    for (const std::string out : {".y", ".x", ".g", ".vf", ".prediction"}) record(id + out);
    record(fb + ".y");
    record(ff + ".y");
  }
  blocks.push_back({{"id", "log"}, {"type", "scope"}, {"params", {{"period", 0.01}}}});
  return {{"blockflow", 1},
          {"name", "side_by_side"},
          {"simulation", {{"t_end", 6.0}, {"solver", "rk4"}, {"max_step", 0.01}}},
          {"blocks", blocks},
          {"connections", conns}};
}

TEST(RtnnKernels, EverySpecialisedSizeComputesWhatTheGenericCopyDoes) {
  for (int N = 1; N <= blocks::rtnn::kMaxSpecialisedN; ++N) {
    SCOPED_TRACE("N = " + std::to_string(N));
    const Ran r = run_with(side_by_side(N));
    EXPECT_EQ(specialised_blocks(*r.diagram), 3);  // the three without the suffix
    const auto& t = r.recorder.trace("log");
    const std::size_t half = t.columns.size() / 2;
    std::size_t compared = 0;
    for (std::size_t row = 0; row < t.rows.size(); ++row)
      for (std::size_t c = 0; c < half; ++c, ++compared)
        ASSERT_EQ(t.rows[row][c], t.rows[row][half + c]) << t.columns[c] << " at t = " << t.t[row];
    EXPECT_GT(compared, 0u);
    // The comparison means something only if the networks learnt: every network's weights (the
    // first values of its discrete state, docs/neural.md) moved from their initial draw.
    const std::pair<std::string, int> inputs[] = {{"id", 1}, {"fb", N}, {"ff", 1}};  // block, M
    for (const std::string suffix : {"", "_generic"})
      for (const auto& [name, M] : inputs) {
        const std::string id = name + suffix;
        const int b = r.diagram->find_block(id);
        ASSERT_GE(b, 0) << id;
        const int at = r.diagram->layout(b).xd_offset, weights = N + N * M + N;  // J, B, C (L = 1)
        EXPECT_NE(r.initial.xd.segment(at, weights), r.final.xd.segment(at, weights)) << id << " did not learn";
      }
  }
}

// Compiled mode (docs/compiled.md) writes every network into its code with its sizes as
// constants, also the sizes the blocks run generically (N = 9 > kMaxSpecialisedN; M = N = 3 in
// the feedback controller) and the _generic copies: the same numbers to the bit as the blocks.
TEST(RtnnKernels, CompiledModeComputesWhatTheBlocksDo) {
  for (int N : {3, 9}) {
    SCOPED_TRACE("N = " + std::to_string(N));
    nlohmann::json doc = side_by_side(N);
    const Ran a = run_with(doc);
    doc["simulation"]["compiled"] = true;
    const Ran b = run_with(doc);
    const auto& x = a.recorder.trace("log");
    const auto& y = b.recorder.trace("log");
    ASSERT_EQ(x.rows.size(), y.rows.size());
    ASSERT_GT(x.rows.size(), 0u);
    for (std::size_t r = 0; r < x.rows.size(); ++r)
      ASSERT_EQ(0, std::memcmp(x.rows[r].data(), y.rows[r].data(), x.rows[r].size() * sizeof(double)))
          << "row " << r << " at t = " << x.t[r];
    ASSERT_EQ(a.final.xd.size(), b.final.xd.size());
    EXPECT_EQ(0, std::memcmp(a.final.xd.data(), b.final.xd.data(), a.final.xd.size() * sizeof(double)));
  }
}

nlohmann::json read_diagram(const std::string& name, double t_end) {
  std::ifstream in(std::filesystem::path(BLOCKFLOW_SOURCE_DIR) / "diagrams" / name);
  nlohmann::json doc = nlohmann::json::parse(in);
  doc["simulation"]["t_end"] = t_end;
  return doc;
}

TEST(RtnnKernels, FiguresOneAndTwoGiveTheSameNumbersWithTheGenericCopy) {
  for (const char* name : {"fig1_direct.json", "fig2_indirect.json"}) {
    SCOPED_TRACE(name);
    const nlohmann::json doc = read_diagram(name, 30.0);
    const Ran fast = run_with(doc);
    const Ran generic = run_with(generic_copy(doc));
    EXPECT_GT(specialised_blocks(*fast.diagram), 0);
    EXPECT_EQ(specialised_blocks(*generic.diagram), 0);
    expect_same_records(fast, generic);
  }
}

}  // namespace
}  // namespace blockflow::testing
