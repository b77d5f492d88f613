// Sample times and the phase order of the major step.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>

#include <nlohmann/json.hpp>

#include "blockflow/diagram_builder.h"
#include "blockflow/registry.h"
#include "blockflow/simulator.h"
#include "engine/test_blocks.h"
#include "support/test_util.h"

namespace blockflow::testing {
namespace {

SimulationSettings settings(double t_end, const char* solver = "rk4", double max_step = 0.0) {
  SimulationSettings s;
  s.t_end = t_end;
  s.solver = solver;
  s.max_step = max_step;
  return s;
}

// A clock read by a probe, both at one period: the probe records the time of each hit.
std::unique_ptr<Diagram> clock_into_probe(double period) {
  DiagramBuilder b;
  b.add_block("clock", std::make_unique<Time>(SampleTime::discrete(period)));
  b.add_block("probe", std::make_unique<Probe>(SampleTime::discrete(period)));
  b.connect("clock.y", "probe.u");
  return b.build();
}

// x' = a x from x(0) = 1, recorded at every major step by a continuous probe; `more` adds
// other blocks beside them.
std::unique_ptr<Diagram> ode_into_probe(double a, const std::function<void(DiagramBuilder&)>& more = {}) {
  Eigen::MatrixXd A(1, 1);
  A << a;
  Eigen::VectorXd x0(1);
  x0 << 1.0;
  DiagramBuilder b;
  b.add_block("ode", std::make_unique<LinearOde>(A, x0));
  b.add_block("probe", std::make_unique<Probe>(SampleTime::continuous()));
  b.connect("ode.y", "probe.u");
  if (more) more(b);
  return b.build();
}

// Hits lie in [0, t_end): a 0.01 s block hits exactly 50 000 times in 500 s.
TEST(Scheduling, DiscreteHitCountIsExactOver500Seconds) {
  DiagramBuilder b;
  b.add_block("count", std::make_unique<Counter>(SampleTime::discrete(0.01)));
  auto d = b.build();
  Simulator sim(*d, settings(500.0));
  sim.run();
  EXPECT_EQ(sim.context().xd[0], 50000.0);
  EXPECT_EQ(sim.hits(0), 50000);
  EXPECT_EQ(sim.context().t, 500.0);
}

// Adding 0.01 fifty thousand times drifts; counting ticks does not.
TEST(Scheduling, HitTimesDoNotDrift) {
  auto d = clock_into_probe(0.01);
  Simulator sim(*d, settings(500.0));
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  const auto& tr = rec.trace("probe");
  ASSERT_EQ(tr.t.size(), 50000u);
  double summed = 0.0;
  for (int k = 0; k < 50000; ++k) summed += 0.01;
  EXPECT_GT(std::fabs(summed - 500.0), 1e-10);  // what float addition would have done
  for (int k = 0; k < 50000; ++k) ASSERT_EQ(tr.t[k], decimal(k, 2)) << k;  // the decimal k / 100 itself
  EXPECT_EQ(tr.rows.back()[0], decimal(49999, 2));
}

// An observer added half-way starts then: on_start when added, then the rows of the hits after
// 0.5 s (0.51 ... 0.99: 49 of them). It used to get rows without on_start, and a recorder
// indexed tables it never made (a crash).
TEST(Scheduling, AnObserverAddedHalfWayStartsThen) {
  auto d = clock_into_probe(0.01);
  Simulator sim(*d, settings(1.0));
  MemoryRecorder early;
  sim.add_observer(&early);
  sim.advance_to(0.5);
  MemoryRecorder late;
  sim.add_observer(&late);
  sim.advance_to(1.0);
  ASSERT_EQ(early.trace("probe").t.size(), 100u);
  const auto& tr = late.trace("probe");
  ASSERT_EQ(tr.t.size(), 49u);
  EXPECT_EQ(tr.t.front(), decimal(51, 2));
  EXPECT_EQ(tr.rows.front()[0], decimal(51, 2));
}

// A block made with one id (its BlockConfig's) and added under another is refused: the
// connections would use one name and the Diagram, its messages and recorders the other.
TEST(Scheduling, ABlockAddedUnderAnotherIdThanItsOwnIsRefused) {
  Diagnostics diags;
  BlockConfig config;
  config.id = "made_as";
  auto block = builtin_registry().create("constant", config, nlohmann::json::object(), "", diags);
  ASSERT_TRUE(block) << diags.size();
  DiagramBuilder b;
  b.add_block("added_as", std::move(block));
  try {
    b.build();
    FAIL() << "built";
  } catch (const DiagramError& e) {
    EXPECT_TRUE(e.has("builder.id_mismatch")) << e.what();
    EXPECT_NE(std::string(e.what()).find("block 'made_as' (constant) was added as 'added_as'"), std::string::npos) << e.what();
  }
}

// A rate elsewhere in the diagram does not move a block's hits. Periods 0.5 and 0.3 have the
// base tick 1/10; searched in floating point it would be 0.3 / 3 = 0.09999999999999999 and the
// 0.5 s hits would fall an ulp early (0.49999999999999994, 0.9999999999999999), so that the hold
// at t = 1 would still read the step at t = 1 as 0. Expected by hand: rows at 0, 0.5, 1, 1.5
// (the decimals), the hold 0, 0, 1, 1.
TEST(Scheduling, AnUnrelatedRateDoesNotShiftHitTimes) {
  const auto r = run_json(R"({"blockflow": 1, "simulation": {"t_end": 2.0}, "blocks": [
      {"id": "st", "type": "step", "params": {"time": 1.0}},
      {"id": "ctl", "type": "zero_order_hold", "params": {"period": 0.5}},
      {"id": "log", "type": "scope", "params": {"period": 0.5}},
      {"id": "c", "type": "constant"},
      {"id": "other", "type": "unit_delay", "params": {"period": 0.3}}],
    "connections": [{"from": "st", "to": "ctl"}, {"from": "ctl", "to": "log"}, {"from": "c", "to": "other"}]})");
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.t.size(), 4u);
  const double expected[] = {0.0, 0.0, 1.0, 1.0};
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(tr.t[k], decimal(5 * k, 1)) << k;
    EXPECT_EQ(tr.rows[k][0], expected[k]) << "t = " << tr.t[k];
  }
}

// The hits are those below t_end, exactly, also in long runs: with periods 3 and 3.0003 (the
// base 1e-4 s, 6.4e7 ticks to t_end = 6381) the 3 s scope's last row is at 6378 and there is none
// at t_end (an estimate of the last tick with 1e-9 of a tick to spare put one there); and
// t_end = 0.30000000000000004 is after the hit at 0.3, so that hit has its row.
TEST(Scheduling, TheLastHitIsTheLastBelowTEnd) {
  const auto r = run_json(R"({"blockflow": 1, "simulation": {"t_end": 6381}, "blocks": [
      {"id": "c", "type": "constant"},
      {"id": "a", "type": "scope", "params": {"period": 3}},
      {"id": "b", "type": "scope", "params": {"period": 3.0003}}],
    "connections": [{"from": "c.y", "to": "a.u1"}, {"from": "c.y", "to": "b.u1"}]})");
  const auto& a = r.recorder.trace("a");
  ASSERT_EQ(a.t.size(), 2127u);  // 0, 3, ..., 6378 = 3 * 2126
  EXPECT_EQ(a.t.back(), 6378.0);
  const auto& b = r.recorder.trace("b");
  ASSERT_EQ(b.t.size(), 2127u);  // 3.0003 * 2126 = 6378.6378 < 6381
  EXPECT_EQ(b.t.back(), decimal(63786378, 4));
  const auto late = run_json(R"({"blockflow": 1, "simulation": {"t_end": 0.30000000000000004}, "blocks": [
      {"id": "c", "type": "constant"}, {"id": "s", "type": "scope", "params": {"period": 0.1}}],
    "connections": [{"from": "c.y", "to": "s.u1"}]})");
  const auto& s = late.recorder.trace("s");
  ASSERT_EQ(s.t.size(), 4u);
  EXPECT_EQ(s.t.back(), 0.3);
}

// Ticks of a decimal period land on the decimals, so a step exactly on a sample is seen at that
// sample: period 0.15, step at 0.45 (3 * 0.15 would be 0.44999999999999996). And the 0.6 and 0.9
// rates' common tick 0.3 puts the 0.9 s hits at 0.9, 1.8, 2.7 (not 3 * 0.3 = 0.8999999999999999).
TEST(Scheduling, TicksOfDecimalPeriodsAreTheDecimals) {
  const auto r = run_json(R"({"blockflow": 1, "simulation": {"t_end": 1.0}, "blocks": [
      {"id": "st", "type": "step", "params": {"time": 0.45}},
      {"id": "z", "type": "zero_order_hold", "params": {"period": 0.15}},
      {"id": "log", "type": "scope", "params": {"period": 0.15}}],
    "connections": [{"from": "st", "to": "z"}, {"from": "z", "to": "log"}]})");
  const auto& tr = r.recorder.trace("log");
  ASSERT_EQ(tr.t.size(), 7u);  // 0, 0.15, ..., 0.9
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(tr.t[k], decimal(15 * k, 2)) << k;
    EXPECT_EQ(tr.rows[k][0], k >= 3 ? 1.0 : 0.0) << "t = " << tr.t[k];
  }
  const auto two = run_json(R"({"blockflow": 1, "simulation": {"t_end": 3.0}, "blocks": [
      {"id": "c", "type": "clock"},
      {"id": "fast", "type": "zero_order_hold", "params": {"period": 0.6}},
      {"id": "slow", "type": "zero_order_hold", "params": {"period": 0.9}},
      {"id": "log", "type": "scope", "params": {"period": 0.9}}],
    "connections": [{"from": "c", "to": "fast"}, {"from": "c", "to": "slow"}, {"from": "slow", "to": "log"}]})");
  const auto& slow = two.recorder.trace("log");
  ASSERT_EQ(slow.t.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(slow.t[k], decimal(9 * k, 1)) << k;
    EXPECT_EQ(slow.rows[k][0], decimal(9 * k, 1)) << k;  // the clock read at the hit
  }
}

// Two rates and an offset: every hit at exactly offset + n period, counts by hand.
TEST(Scheduling, TwoRateDiagramHitsAtExactTimes) {
  DiagramBuilder b;
  b.add_block("fast_clock", std::make_unique<Time>(SampleTime::discrete(0.01)));
  b.add_block("fast", std::make_unique<Probe>(SampleTime::discrete(0.01)));
  b.add_block("slow_clock", std::make_unique<Time>(SampleTime::discrete(0.025, 0.005)));
  b.add_block("slow", std::make_unique<Probe>(SampleTime::discrete(0.025, 0.005)));
  b.connect("fast_clock.y", "fast.u");
  b.connect("slow_clock.y", "slow.u");
  auto d = b.build();
  EXPECT_DOUBLE_EQ(d->base_period(), 0.005);
  ASSERT_EQ(d->rates().size(), 2u);
  Simulator sim(*d, settings(1.0));
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  const auto& fast = rec.trace("fast");
  const auto& slow = rec.trace("slow");
  ASSERT_EQ(fast.t.size(), 100u);  // 0 ... 0.99
  ASSERT_EQ(slow.t.size(), 40u);   // 0.005, 0.030, ..., 0.980
  for (std::size_t n = 0; n < fast.t.size(); ++n) EXPECT_NEAR(fast.t[n], 0.01 * n, 1e-15);
  for (std::size_t n = 0; n < slow.t.size(); ++n) {
    EXPECT_NEAR(slow.t[n], 0.005 + 0.025 * n, 1e-15);
    EXPECT_EQ(slow.rows[n][0], slow.t[n]);
  }
}

TEST(Scheduling, IncommensurateRatesAreRejected) {
  DiagramBuilder b;
  b.add_block("a", std::make_unique<Counter>(SampleTime::discrete(1.0)));
  b.add_block("b", std::make_unique<Counter>(SampleTime::discrete(M_PI)));
  try {
    b.build();
    FAIL();
  } catch (const DiagramError& e) {
    EXPECT_TRUE(e.has("sample_time.incommensurate")) << e.what();
  }
}

// A period a little off a multiple of another (0.0333333333 against 0.1: 1/30 less 3e-11)
// is refused, not snapped to 1/30 with the 0.1 s rate then hitting at 0.0999999999 k (31
// times in 3 s instead of 30). The double nearest 1/30 is accepted: 0.1 = 3 of its ticks up
// to round-off, and the 0.1 s block hits exactly 30 times, the last at 2.9.
TEST(Scheduling, APeriodOffAMultipleByMoreThanRoundOffIsRefused) {
  auto two_rates = [](double slow, double fast) {
    DiagramBuilder b;
    b.add_block("slow_clock", std::make_unique<Time>(SampleTime::discrete(slow)));
    b.add_block("slow", std::make_unique<Probe>(SampleTime::discrete(slow)));
    b.add_block("fast", std::make_unique<Counter>(SampleTime::discrete(fast)));
    b.connect("slow_clock.y", "slow.u");
    return b.build();
  };
  try {
    two_rates(0.1, 0.0333333333);
    FAIL() << "0.1 and 0.0333333333 accepted";
  } catch (const DiagramError& e) {
    EXPECT_TRUE(e.has("sample_time.incommensurate")) << e.what();
    // The message names the block behind each time, not just the numbers.
    const std::string m = e.what();
    EXPECT_NE(m.find("0.1 s (block 'slow_clock' ("), std::string::npos) << m;
    EXPECT_NE(m.find("0.0333333333 s (block 'fast' ("), std::string::npos) << m;
  }
  auto d = two_rates(0.1, 1.0 / 30.0);
  Simulator sim(*d, settings(3.0));
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  const auto& tr = rec.trace("slow");
  ASSERT_EQ(tr.t.size(), 30u);
  for (std::size_t n = 0; n < tr.t.size(); ++n) EXPECT_NEAR(tr.t[n], 0.1 * static_cast<double>(n), 1e-14) << n;
  EXPECT_EQ(sim.hits(d->rate_of(d->find_block("fast"))), 90);
}

// An inherited-rate block driven by a discrete one runs at that rate and holds in between:
// the probe at 0.001 s sees a staircase.
TEST(Scheduling, InheritedRateFollowsItsDriverAndHolds) {
  DiagramBuilder b;
  b.add_block("clock", std::make_unique<Time>(SampleTime::discrete(0.1)));
  b.add_block("scale", std::make_unique<Scale>(2.0));
  b.add_block("probe", std::make_unique<Probe>(SampleTime::discrete(0.05)));
  b.connect("clock.y", "scale.u");
  b.connect("scale.y", "probe.u");
  auto d = b.build();
  EXPECT_EQ(d->rate_of(d->find_block("scale")), d->rate_of(d->find_block("clock")));
  Simulator sim(*d, settings(0.5));
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  const auto& tr = rec.trace("probe");
  ASSERT_EQ(tr.t.size(), 10u);
  for (std::size_t n = 0; n < 10; ++n) EXPECT_NEAR(tr.rows[n][0], 2.0 * 0.1 * static_cast<double>(n / 2), 1e-15) << n;
}

// Outputs -> updates -> observers: an accumulator y(k) = xd(k), xd(k+1) = xd(k) + u(k) fed
// by its own output plus one gives 0, 1, 3, 7, ... only if the outputs of step k are
// computed before its update.
class Accumulator : public Block {
 public:
  Accumulator() {
    add_input("u", 1);
    add_output("y", 1);
    set_no_direct_feedthrough();
    set_discrete_state_size(1);
    set_sample_time(SampleTime::discrete(1.0));
  }
  void output(const BlockContext& c) const override { c.out(0) = c.xd(); }
  void update(const BlockContext& c, Vector xd) const override { xd[0] += c.in_scalar(0); }
};

class PlusOne : public Block {
 public:
  PlusOne() {
    add_input("u", 1);
    add_output("y", 1);
  }
  void output(const BlockContext& c) const override { c.out_scalar(0) = c.in_scalar(0) + 1.0; }
};

TEST(Scheduling, PhaseOrderOutputsThenUpdatesThenObservers) {
  DiagramBuilder b;
  b.add_block("acc", std::make_unique<Accumulator>());
  b.add_block("inc", std::make_unique<PlusOne>());
  b.add_block("probe", std::make_unique<Probe>(SampleTime::discrete(1.0)));
  b.connect("acc.y", "inc.u");
  b.connect("inc.y", "acc.u");
  b.connect("acc.y", "probe.u");
  auto d = b.build();
  Simulator sim(*d, settings(5.0));
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  const auto& tr = rec.trace("probe");
  // xd: 0 -> 0 + 1 = 1 -> 1 + 2 = 3 -> 3 + 4 = 7 -> 15; the observer sees the output of the
  // step, computed before its update.
  ASSERT_EQ(tr.t.size(), 5u);
  const double expected[] = {0, 1, 3, 7, 15};
  for (int k = 0; k < 5; ++k) EXPECT_EQ(tr.rows[k][0], expected[k]);
  EXPECT_EQ(sim.context().xd[0], 31.0);
}

// Direct feedthrough is per input (block.h): output "held" comes from the state and is
// declared not to read u, output "echo" reads u. A loop held -> inc -> u is still algebraic,
// since output() computes both at once and so needs u first; declaring u -> echo too (u feeds
// nothing) makes it a valid loop: held(k) = xd(k), xd(k+1) = u(k) = held(k) + 1.
class HeldAndEcho : public Block {
 public:
  explicit HeldAndEcho(bool echo_reads_u) {
    add_input("u", 1);
    add_output("held", 1);
    add_output("echo", 1);
    set_direct_feedthrough(0, 0, false);
    if (!echo_reads_u) set_direct_feedthrough(0, 1, false);
    set_discrete_state_size(1);
    set_sample_time(SampleTime::discrete(1.0));
  }
  void output(const BlockContext& c) const override {
    c.out_scalar(0) = c.xd()[0];
    c.out_scalar(1) = c.xd()[0];
  }
  void update(const BlockContext& c, Vector xd) const override { xd[0] = c.in_scalar(0); }
};

std::unique_ptr<Diagram> held_loop(bool echo_reads_u) {
  DiagramBuilder b;
  b.add_block("he", std::make_unique<HeldAndEcho>(echo_reads_u));
  b.add_block("inc", std::make_unique<PlusOne>());
  b.add_block("probe", std::make_unique<Probe>(SampleTime::discrete(1.0)));
  b.connect("he.held", "inc.u");
  b.connect("inc.y", "he.u");
  b.connect("he.echo", "probe.u");
  return b.build();
}

TEST(Scheduling, AnInputThatFeedsAnyOutputKeepsTheLoopAlgebraic) {
  try {
    held_loop(true);
    ADD_FAILURE() << "the loop through he.u must be refused";
  } catch (const DiagramError& e) {
    ASSERT_TRUE(e.has("algebraic_loop")) << e.what();
    const std::string m = e.diagnostics().front().message;
    EXPECT_NE(m.find("block 'he' declares that u does not feed held, but it feeds echo"), std::string::npos) << m;
  }
}

TEST(Scheduling, AnInputThatFeedsNoOutputBreaksTheLoop) {
  auto d = held_loop(false);
  Simulator sim(*d, settings(4.0));
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  const auto& tr = rec.trace("probe");
  ASSERT_EQ(tr.t.size(), 4u);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(tr.rows[k][0], static_cast<double>(k));  // 0, 1, 2, 3
}

// A continuous probe records every major step, t = 0 and t_end included; fixed-step solvers
// take equal steps no longer than max_step between hits.
TEST(Scheduling, FixedStepSubdividesEquallyBetweenHits) {
  auto d = ode_into_probe(0.0, [](DiagramBuilder& b) { b.add_block("tick", std::make_unique<Counter>(SampleTime::discrete(0.1))); });
  Simulator sim(*d, settings(0.25, "rk4", 0.04));
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  // [0, 0.1]: 3 steps of 1/30; [0.1, 0.2]: 3 steps; [0.2, 0.25]: 2 steps of 0.025.
  const auto& t = rec.trace("probe").t;
  ASSERT_EQ(t.size(), 9u);
  EXPECT_EQ(sim.steps(), 8);
  EXPECT_EQ(t[0], 0.0);
  EXPECT_NEAR(t[1], 0.1 / 3, 1e-15);
  EXPECT_EQ(t[3], 0.1);
  EXPECT_EQ(t[6], 0.2);
  EXPECT_NEAR(t[7], 0.225, 1e-15);
  EXPECT_EQ(t[8], 0.25);
}

// A run can be paused and resumed: advance_to(a) then advance_to(b) gives the same hits as
// one run when a is a hit time.
TEST(Scheduling, AdvanceInTwoPartsMatchesOneRun) {
  auto make = [] {
    DiagramBuilder b;
    b.add_block("count", std::make_unique<Counter>(SampleTime::discrete(0.01)));
    return b.build();
  };
  auto d1 = make();
  Simulator one(*d1, settings(2.0));
  one.run();
  auto d2 = make();
  Simulator two(*d2, settings(2.0));
  two.advance_to(1.0);
  EXPECT_EQ(two.context().xd[0], 101.0);  // hits at 0 ... 1.00 inclusive
  two.advance_to(2.0);
  EXPECT_EQ(two.context().xd[0], one.context().xd[0]);
  EXPECT_EQ(one.context().xd[0], 200.0);
}

// The fixed step over one long interval (no discrete rate: the whole run): n = t_end / max_step
// steps of h = t_end / n, step k ending at exactly k h, not at a sum of k steps that drifts
// (over 100 000 steps the sum is off by ~1e-9 and takes a step more or less).
TEST(Scheduling, FixedStepTimesAreMultiplesOfTheStepOverALongInterval) {
  auto d = ode_into_probe(-0.1);
  Simulator sim(*d, settings(100.0, "rk4", 0.001));
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  EXPECT_EQ(sim.steps(), 100000);
  const auto& t = rec.trace("probe").t;
  ASSERT_EQ(t.size(), 100001u);
  const double h = 100.0 / 100000.0;
  for (std::size_t k = 0; k < t.size(); k += 997) ASSERT_EQ(t[k], static_cast<double>(k) * h) << "step " << k;
  EXPECT_EQ(t.back(), 100.0);
  // x = e^{-0.1 t}: RK4's global error at h = 1e-3 is far below 1e-12.
  EXPECT_NEAR(sim.context().x[0], std::exp(-10.0), 1e-12);
}

// A block's next_time_event(t) is asked when an interval starts (t = 0, and each time one ends:
// at a hit, an event or t_stop), not before each of the solver's steps inside it: the first
// event after any t in the interval is the one the block gave at its start. Events at 0.35 and
// 0.7 with 0.1 s solver steps: asked at 0, 0.35 and 0.7 only (it was 11 times, once per step),
// and the major steps still land exactly on both.
TEST(Scheduling, TimeEventsAreAskedOncePerInterval) {
  class Events : public Block {
   public:
    explicit Events(int* asked) : asked_(asked) {
      add_output("y", 1);
      set_sample_time(SampleTime::fixed_in_minor_step());
    }
    void output(const BlockContext& c) const override { c.out_scalar(0) = c.time() >= 0.35 ? 1.0 : 0.0; }
    double next_time_event(double t) const override {
      ++*asked_;
      if (t < 0.35) return 0.35;
      if (t < 0.7) return 0.7;
      return std::numeric_limits<double>::infinity();
    }

   private:
    int* asked_;
  };
  int asked = 0;
  auto d = ode_into_probe(0.0, [&](DiagramBuilder& b) { b.add_block("events", std::make_unique<Events>(&asked)); });
  Simulator sim(*d, settings(1.0, "rk4", 0.1));
  MemoryRecorder rec;
  sim.add_observer(&rec);
  sim.run();
  EXPECT_EQ(asked, 3);
  // [0, 0.35]: 4 steps of 0.0875; [0.35, 0.7]: 4 of 0.0875; [0.7, 1]: 3 of 0.1.
  EXPECT_EQ(sim.steps(), 11);
  const auto& t = rec.trace("probe").t;
  ASSERT_EQ(t.size(), 12u);
  EXPECT_EQ(t[4], 0.35);
  EXPECT_EQ(t[8], 0.7);
  EXPECT_EQ(t[11], 1.0);
}

}  // namespace
}  // namespace blockflow::testing
