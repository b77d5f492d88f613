#include "sinks/mse.h"

#include <cmath>
#include <limits>
#include <utility>

#include "block_util.h"
#include "blockflow/codegen.h"
#include "builtin_blocks.h"
#include "kernel_texts.h"
#include "kernels/mse_kernel.h"

namespace blockflow::blocks {

Mse::Mse(const Params& p)
    : from_(p.number("from")), to_(p.has("to") ? p.number("to") : std::numeric_limits<double>::infinity()) {
  if (!(from_ < to_)) throw ParamError("to", "expected to > from (" + num(from_) + " s), got " + num(to_) + " s");
  add_input("reference", 1);
  add_input("output", 1);
  add_output("y", 1);
  set_discrete_state_size(3);
  set_sample_time(discrete_sample_time(p));
}

bool Mse::in_window(double t) const { return kernels::mse_in_window(from_, to_, t); }

void Mse::output(const BlockContext& ctx) const {
  const ConstVector s = ctx.xd();
  double num = s[0], den = s[1];
  if (in_window(ctx.time())) {
    const double r = ctx.in_scalar(0), e = r - ctx.in_scalar(1);
    num += e * e;
    den += r * r;
  }
  ctx.out_scalar(0) = kernels::mse_percent(num, den);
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

// Compiled mode: the same kernel, with the window written in.
bool Mse::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase == CodePhase::Derivatives) return false;
  w.prelude("kernels/mse_kernel.h", kernel_text::mse_kernel);
  const std::string window = "blockflow::kernels::mse_in_window(" + CodeWriter::number(from_) + ", " +
                             CodeWriter::number(to_) + ", " + w.t() + ")";
  if (phase == CodePhase::Output) {
    w.line("{");
    w.line("  double num = " + w.xd(0) + ", den = " + w.xd(1) + ";");
    w.line("  if (" + window + ") { const double r = " + w.in(0) + ", e = r - " + w.in(1) +
           "; num += e * e; den += r * r; }");
    w.line("  " + w.out(0) + " = blockflow::kernels::mse_percent(num, den);");
    w.line("}");
    return true;
  }
  w.line("if (" + window + ") { const double r = " + w.in(0) + ", e = r - " + w.in(1) + "; " + w.xd(0) + " += e * e; " +
         w.xd(1) + " += r * r; " + w.xd(2) + " += 1.0; }");
  return true;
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
