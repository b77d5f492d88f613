#pragma once
// Tracking metric MSE% of SPEC §S11, over the samples of a time window.
//
//   inputs: reference (1) r, output (1) y     output: y (1) the running MSE% so far (0 until
//                                              a sample with r != 0 has been taken)
//   rate: discrete {period, offset}            discrete state: [sum (r - y)^2, sum r^2, samples]
//
//     MSE%(W) = 100 * sum_{k in W} (r(k) - y(k))^2 / sum_{k in W} r(k)^2
//     W = the hits t_k with from <= t_k < to
//
//   params: period (s), offset (s), from (s, default 0), to (s, default: no end)
//
// The window's edges are compared with a relative slack of 1e-9, so that from = 430 takes the
// sample at t = 430 however the tick's time rounds. The final value is reported as the metric
// metrics.<block id> in summary.json (null when sum r^2 = 0); the output y is the same quantity
// while the run goes, for plotting.
#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class Mse final : public Block {
 public:
  explicit Mse(const Params& params);
  void output(const BlockContext& ctx) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
  void update(const BlockContext& ctx, Vector xd) const override;
  void report_metrics(const BlockContext& ctx, std::vector<Metric>& out) const override;

 private:
  bool in_window(double t) const;
  double from_, to_;
};

}  // namespace blockflow::blocks
