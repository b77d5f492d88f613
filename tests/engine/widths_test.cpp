// Width inference along connections.
#include <gtest/gtest.h>

#include <cmath>

#include "support/test_util.h"

namespace blockflow::testing {
namespace {

// x'' = -x as integrator -> integrator -> gain(-1) -> back: every block inherits its width, so
// nothing fixes it; as in Simulink the loop is taken as scalar. x(t) = cos t.
TEST(Widths, LoopOfInheritingBlocksIsScalar) {
  auto r = run_json(R"({"blockflow": 1, "simulation": {"t_end": 3.0, "solver": "rk4", "max_step": 0.001},
    "blocks": [{"id": "v", "type": "integrator"}, {"id": "x", "type": "integrator", "params": {"initial": 1}},
               {"id": "k", "type": "gain", "params": {"k": -1}}, {"id": "log", "type": "scope", "params": {"period": 0.5}}],
    "connections": [{"from": "x.y", "to": "k.u"}, {"from": "k.y", "to": "v.u"}, {"from": "v.y", "to": "x.u"},
                    {"from": "x.y", "to": "log.u1"}]})");
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns, std::vector<std::string>{"x.y"});
  for (std::size_t k = 0; k < tr.t.size(); ++k) EXPECT_NEAR(tr.rows[k][0], std::cos(tr.t[k]), 1e-11);
}

// A vector initial fixes the width for the whole loop: x' = -x on three states.
TEST(Widths, VectorInitialFixesTheWidthOfTheLoop) {
  auto r = run_json(R"({"blockflow": 1, "simulation": {"t_end": 1.0, "solver": "rk4", "max_step": 0.001},
    "blocks": [{"id": "x", "type": "integrator", "params": {"initial": [1, 2, 3]}},
               {"id": "k", "type": "gain", "params": {"k": -1}}, {"id": "log", "type": "scope"}],
    "connections": [{"from": "x.y", "to": "k.u"}, {"from": "k.y", "to": "x.u"}, {"from": "x.y", "to": "log.u1"}]})");
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.columns, (std::vector<std::string>{"x.y[0]", "x.y[1]", "x.y[2]"}));
  const auto& last = tr.rows.back();
  EXPECT_EQ(tr.t.back(), 1.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(last[i], (i + 1) * std::exp(-1.0), 1e-12);
}

// Widths flow forwards through inheriting blocks: constant(3) -> gain -> saturation -> scope.
TEST(Widths, InheritedWidthsPropagateForwards) {
  auto d = build_json(R"({"blockflow": 1, "simulation": {"t_end": 1.0},
    "blocks": [{"id": "c", "type": "constant", "params": {"value": [1, 2, 3]}}, {"id": "g", "type": "gain", "params": {"k": 2}},
               {"id": "s", "type": "saturation"}, {"id": "log", "type": "scope"}],
    "connections": [{"from": "c.y", "to": "g.u"}, {"from": "g.y", "to": "s.u"}, {"from": "s.y", "to": "log.u1"}]})");
  EXPECT_EQ(d->layout(d->find_block("s")).output_width[0], 3);
  EXPECT_EQ(d->layout(d->find_block("log")).input_width[0], 3);
}

}  // namespace
}  // namespace blockflow::testing
