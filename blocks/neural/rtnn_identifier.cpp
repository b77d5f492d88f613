#include "neural/rtnn_identifier.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "builtin_blocks.h"

namespace blockflow::blocks {

// Discrete state: Net | X (N) | X_prev (N) | U_prev (M).
// Work, what output() leaves for update(): the net as learnt at this hit (when it learnt) | X̂ (N)
// | 1 if it learnt, else 0 | Scratch | X_f (N). output() reads the state and never writes it;
// update() copies the learnt net back only when there is one.
namespace {
struct State {
  State(double* p, const rtnn::Shape& s)
      : net(p, s),
        X(p + rtnn::Net::size(s), s.N),
        X_prev(p + rtnn::Net::size(s) + s.N, s.N),
        U_prev(p + rtnn::Net::size(s) + 2 * s.N, s.M) {}
  static int size(const rtnn::Shape& s) { return rtnn::Net::size(s) + 2 * s.N + s.M; }
  rtnn::Net net;
  rtnn::Vec X, X_prev, U_prev;
};
}  // namespace

RtnnIdentifier::RtnnIdentifier(const BlockConfig& config)
    : np_(rtnn::read_network_params(config)),
      eta_x_(config.params.number("eta_x")),
      linear_prediction_(config.params.string("prediction") == "linear"),
      has_learn_(std::find(config.connected_inputs.begin(), config.connected_inputs.end(), "learn") !=
                 config.connected_inputs.end()),
      predicts_(config.output_connected("g") || config.output_connected("vf")) {
  const rtnn::Shape& s = np_.shape;
  add_input("u", s.M);
  add_input("target", s.L);
  if (has_learn_) add_input("learn", 1);
  add_output("y", s.L);
  add_output("x", s.N);
  add_output("g", s.L * s.M);
  add_output("vf", s.L);
  add_output("prediction", s.L);
  for (int o = 0; o < num_outputs(); ++o) set_direct_feedthrough(0, o, false);  // strictly proper in u
  set_discrete_state_size(State::size(s));
  set_work_size(rtnn::Net::size(s) + s.N + 1 + rtnn::Scratch::size(s) + s.N);
  set_sample_time(SampleTime::discrete(np_.period, np_.offset));
}

void RtnnIdentifier::initialize(Vector, Vector xd0) const {
  xd0.setZero();
  xd0.head(np_.initial.size()) = np_.initial;
}

void RtnnIdentifier::output(const BlockContext& ctx) const {
  const rtnn::Shape& sh = np_.shape;
  const int net_size = rtnn::Net::size(sh);
  const State st(const_cast<double*>(ctx.xd().data()), sh);  // read only
  double* const wk = ctx.work().data();
  rtnn::Vec X_hat(wk + net_size, sh.N);
  double& learnt = wk[net_size + sh.N];
  rtnn::Scratch sc(wk + net_size + sh.N + 1, sh);
  rtnn::Vec Xf(wk + net_size + sh.N + 1 + rtnn::Scratch::size(sh), sh.N);

  const ConstVector T = ctx.in(1);
  const double w = has_learn_ ? ctx.in_scalar(2) : 1.0;
  rtnn::forward(st.net, st.X, sc);
  ctx.out(4) = sc.Y;  // ŷ(k|k−1), before this hit's correction
  for (int l = 0; l < sh.L; ++l) sc.E[l] = T[l] - sc.Y[l];
  learnt = w > 0.0 ? 1.0 : 0.0;
  if (w > 0.0) {
    std::copy_n(st.net.J.data(), net_size, wk);
    rtnn::Net next(wk, sh);
    rtnn::backprop(st.net, st.X_prev, st.U_prev, sc, w);  // R (for the correction) unweighted
    rtnn::apply(next, sc, np_.eta, np_.alpha, np_.J_max);
  } else {
    rtnn::backprop_state(st.net, sc);
  }
  const rtnn::Net net(w > 0.0 ? wk : const_cast<double*>(ctx.xd().data()), sh);  // the weights from now on
  for (int n = 0; n < sh.N; ++n) X_hat[n] = st.X[n] + eta_x_ * sc.R[n];  // X̂(k)
  rtnn::forward(net, X_hat, sc);
  ctx.out(0) = sc.Y;
  ctx.out(1) = X_hat;
  if (!predicts_) return;  // nothing reads g or vf (the direct scheme): N tanh fewer per hit
  Vector g = ctx.out(2);
  Vector vf = ctx.out(3);
  // Xf = J ⊙ X̂; vf = C f(Xf); g = C diag(f'(Xf)) B, f = tanh (tangent) or the identity (linear).
  const double* C = net.C.data();
  for (int n = 0; n < sh.N; ++n) Xf[n] = net.J[n] * X_hat[n];
  if (!linear_prediction_)
    for (int n = 0; n < sh.N; ++n) Xf[n] = std::tanh(Xf[n]);
  for (int l = 0; l < sh.L; ++l) {
    double acc = 0.0;
    for (int n = 0; n < sh.N; ++n) acc += C[l + sh.L * n] * Xf[n];
    vf[l] = acc;
  }
  for (int n = 0; n < sh.N; ++n) Xf[n] = linear_prediction_ ? 1.0 : 1.0 - Xf[n] * Xf[n];
  for (int m = 0; m < sh.M; ++m)
    for (int l = 0; l < sh.L; ++l) {
      double sum = 0.0;
      for (int n = 0; n < sh.N; ++n) sum += C[l + sh.L * n] * Xf[n] * net.B(n, m);
      g[l + sh.L * m] = sum;
    }
}

void RtnnIdentifier::update(const BlockContext& ctx, Vector xd) const {
  const rtnn::Shape& sh = np_.shape;
  const int net_size = rtnn::Net::size(sh);
  const double* const wk = ctx.work().data();
  State st(xd.data(), sh);
  if (wk[net_size + sh.N] != 0.0) std::copy_n(wk, net_size, xd.data());  // the weights learnt at this hit
  std::copy_n(wk + net_size, sh.N, st.X.data());                          // X = X̂(k)
  rtnn::advance(st.net, st.X, st.X_prev, ctx.in(0), st.U_prev);
}

void register_rtnn_identifier(Registry& registry) {
  BlockTypeInfo info;
  info.type = "rtnn_identifier";
  info.category = "neural";
  info.doc =
      "One local model of the RTNN multi-model identifier (SPEC S5-S8): X(k+1) = J.X^(k) + B u(k), "
      "y = tanh(C tanh X). At each hit: forward at X(k); E = target - y; when the rule weight w = learn > 0 the "
      "weights learn by backpropagation with momentum (eqs. 5-9, error E*w); the state is always corrected, "
      "X^ = X + eta_x R (S7); y and x are then recomputed from X^ with the new weights. g and vf give the one-step "
      "prediction y(k+1) ~ vf + g u(k) for the indirect law: tangent-linear (prediction = tangent: vf = C tanh(J.X^), "
      "g = C diag(1 - tanh^2(J.X^)) B) or as eq. 14 prints it (linear: vf = C J X^, g = C B). Initial weights: "
      "drawn (seed, stream; see docs/neural.md#initial-weights) or loaded (initial_weights); momentum memories "
      "and states start at 0.";
  info.inputs = {{"u", "M", "model input u(k) (normalised); no direct feedthrough"},
                 {"target", "L", "measured plant output T(k) (normalised)"},
                 {"learn", "1", "optional: fuzzy rule weight w(k) in [0, 1]; learns only when w > 0; absent: 1"}};
  info.outputs = {{"y", "L", "model output y^(k) after the state correction"},
                  {"x", "N", "corrected state X^(k)"},
                  {"g", "L*M", "one-step input gain (column-major L x M)"},
                  {"vf", "L", "free response of the next output"},
                  {"prediction", "L", "one-step prediction y^(k|k-1): the output at X(k), before the correction"}};
  info.params = rtnn::network_param_specs({0.9, 0.999, -0.05, 0.05, -0.5, 0.5}, 1);
  info.params.push_back(param("eta_x", ParamType::Number).def(1.0).nonnegative()
                            .doc("state correction gain of S7 (0: a pure parallel model)"));
  info.params.push_back(param("prediction", ParamType::String).def("tangent").one_of({"tangent", "linear"})
                            .doc("what g and vf are: tangent-linear (S10, eq. 14') or eq. 14's linear form"));
  info.factory = make_factory<RtnnIdentifier>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
