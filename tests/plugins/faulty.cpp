// "testfaulty": one block type, "faulty", whose code throws from the call its `where`
// parameter names (tests/engine/block_failure_test.cpp): a plugin with a bug.
#include <blockflow/plugin_api.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace {
using namespace blockflow;

// Throws from the call named by `where`, from t >= `from` on for the run-time calls; a
// std::runtime_error, or an int when `plain` is true. One continuous state (x' = 1, the output)
// and one discrete state; for where = "next_time_event" (or "nan_time_event": it returns NaN
// instead of throwing; "creeping_time_event": the next double after t, for ever) no continuous
// state and fixed in minor step instead, since only such a block's next_time_event is asked.
class Faulty : public Block {
 public:
  explicit Faulty(const BlockConfig& c)
      : where_(c.params.string("where")), from_(c.params.number("from")), plain_(c.params.boolean("plain")) {
    if (where_ == "constructor") fail();
    add_input("u", kInheritWidth);
    add_output("y", 1);
    if (time_events()) set_sample_time(SampleTime::fixed_in_minor_step());
    else set_continuous_state_size(1);
    set_discrete_state_size(1);
  }
  void resolve_widths(std::span<const int>) override {
    if (where_ == "resolve_widths") fail();
  }
  void initialize(Vector, Vector) const override {
    if (where_ == "initialize") fail();
  }
  void output(const BlockContext& ctx) const override {
    at(ctx, "output");
    ctx.out_scalar(0) = time_events() ? ctx.time() : ctx.x()[0];
  }
  double next_time_event(double t) const override {
    if (where_ == "next_time_event" && t >= from_) fail();
    if (where_ == "nan_time_event" && t >= from_) return std::numeric_limits<double>::quiet_NaN();
    if (where_ == "creeping_time_event" && t >= from_) return std::nextafter(t, 2.0 * t + 1.0);
    return std::numeric_limits<double>::infinity();
  }
  void derivatives(const BlockContext& ctx, Vector xdot) const override {
    at(ctx, "derivatives");
    xdot[0] = 1.0;
  }
  void update(const BlockContext& ctx, Vector xd) const override {
    at(ctx, "update");
    xd[0] += 1.0;
  }
  void report_metrics(const BlockContext&, std::vector<Metric>& out) const override {
    if (where_ == "report_metrics") fail();
    out.push_back({"", 1.0});
  }

 private:
  bool time_events() const {
    return where_ == "next_time_event" || where_ == "nan_time_event" || where_ == "creeping_time_event";
  }
  void at(const BlockContext& ctx, const char* call) const {
    if (where_ == call && ctx.time() >= from_) fail();
  }
  [[noreturn]] void fail() const {
    if (plain_) throw 42;
    throw std::runtime_error("boom in " + where_);
  }
  std::string where_;
  double from_;
  bool plain_;
};

void register_blocks(Registry& registry) {
  BlockTypeInfo info;
  info.type = "faulty";
  info.category = "test";
  info.doc = "Throws from the call named by `where`.";
  info.params = {param("where", ParamType::String), param("from", ParamType::Number).def(0.0),
                 param("plain", ParamType::Boolean).def(false)};
  info.factory = make_factory<Faulty>();
  registry.add(std::move(info));
}
}  // namespace

BLOCKFLOW_PLUGIN("testfaulty", "1.0", register_blocks)
