#include "sinks/mse.h"

#include <cmath>
#include <limits>
#include <utility>

#include "block_util.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

namespace {
double percent(double num, double den) { return den > 0.0 ? 100.0 * num / den : 0.0; }
double slack(double t) { return 1e-9 * std::max(1.0, std::fabs(t)); }
}  // namespace

Mse::Mse(const Params& p)
    : from_(p.number("from")), to_(p.has("to") ? p.number("to") : std::numeric_limits<double>::infinity()) {
  if (!(from_ < to_)) throw ParamError("to", "expected to > from (" + num(from_) + " s), got " + num(to_) + " s");
  add_input("reference", 1);
  add_input("output", 1);
  add_output("y", 1);
  set_discrete_state_size(3);
  set_sample_time(discrete_sample_time(p));
}

bool Mse::in_window(double t) const {
  return t >= from_ - slack(from_) && (std::isinf(to_) || t < to_ - slack(to_));
}

void Mse::output(const BlockContext& ctx) const {
  const ConstVector s = ctx.xd();
  double num = s[0], den = s[1];
  if (in_window(ctx.time())) {
    const double r = ctx.in_scalar(0), e = r - ctx.in_scalar(1);
    num += e * e;
    den += r * r;
  }
  ctx.out_scalar(0) = percent(num, den);
}

void Mse::update(const BlockContext& ctx, Vector xd) const {
  if (!in_window(ctx.time())) return;
  const double r = ctx.in_scalar(0), e = r - ctx.in_scalar(1);
  xd[0] += e * e;
  xd[1] += r * r;
  xd[2] += 1.0;
}

void Mse::report_metrics(const BlockContext& ctx, std::vector<Metric>& out) const {
  const ConstVector s = ctx.xd();
  out.push_back({"", s[1] > 0.0 ? 100.0 * s[0] / s[1] : std::numeric_limits<double>::quiet_NaN()});
}

void register_mse(Registry& registry) {
  BlockTypeInfo info;
  info.type = "mse";
  info.category = "sinks";
  info.doc =
      "Tracking metric MSE% = 100 sum (r - y)^2 / sum r^2 over the hits t_k with from <= t_k < to (SPEC S11). "
      "The final value is reported in summary.json as metrics.<block id> (null when sum r^2 = 0, as for a window with "
      "no hit in the run, e.g. from >= t_end; `run` then prints a note); the output y is "
      "the running value, for plotting (0 until a sample with r != 0).";
  info.inputs = {{"reference", "1", "reference r"}, {"output", "1", "plant output y"}};
  info.outputs = {{"y", "1", "running MSE% (percent)"}};
  info.params = {
      param("period", ParamType::Number).unit("s").positive().doc("sampling period of the metric"),
      offset_param(),
      param("from", ParamType::Number).def(0).unit("s").doc("window start (included)"),
      param("to", ParamType::Number).optional().unit("s").doc("window end (excluded); absent: the end of the run"),
  };
  info.factory = make_factory<Mse>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
