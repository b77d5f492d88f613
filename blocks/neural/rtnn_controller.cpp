#include "neural/rtnn_controller.h"

#include <algorithm>
#include <utility>

#include "builtin_blocks.h"

namespace blockflow::blocks {

// Discrete state: Net | X(k) (N) | X(k−1) (N) | X(k−2) (N) | u(k−1) (M) | u(k−2) (M) | w(k−1) |
// Z(k−1) (N) | Y(k−1) (L), as it stands at the start of hit k: Z(k−1), Y(k−1) are the forward
// values of hit k−1 (its snapshot, SPEC §S9.3), kept so that learning at hit k need not compute
// them again. Work, what output() leaves for update(): the net as learnt at this hit (when it
// learnt) | 1 if it learnt, else 0 | Scratch. output() reads the state and never writes it.
namespace {
struct State {
  State(double* p, const rtnn::Shape& s)
      : net(p, s),
        X(p + rtnn::Net::size(s), s.N),
        X1(p + rtnn::Net::size(s) + s.N, s.N),
        X2(p + rtnn::Net::size(s) + 2 * s.N, s.N),
        U1(p + rtnn::Net::size(s) + 3 * s.N, s.M),
        U2(p + rtnn::Net::size(s) + 3 * s.N + s.M, s.M),
        w1(p[rtnn::Net::size(s) + 3 * s.N + 2 * s.M]),
        Z1(p + rtnn::Net::size(s) + 3 * s.N + 2 * s.M + 1, s.N),
        Y1(p + rtnn::Net::size(s) + 4 * s.N + 2 * s.M + 1, s.L) {}
  static int size(const rtnn::Shape& s) { return rtnn::Net::size(s) + 4 * s.N + 2 * s.M + 1 + s.L; }
  rtnn::Net net;
  rtnn::Vec X, X1, X2, U1, U2;
  double& w1;
  rtnn::Vec Z1, Y1;
};
}  // namespace

RtnnController::RtnnController(const BlockConfig& config, double error_sign)
    : np_(rtnn::read_network_params(config)),
      sign_(error_sign * config.params.number("plant_sign")),
      has_learn_(std::find(config.connected_inputs.begin(), config.connected_inputs.end(), "learn") !=
                 config.connected_inputs.end()) {
  const double ps = config.params.number("plant_sign");
  if (ps != 1.0 && ps != -1.0) throw ParamError("plant_sign", "expected +1 or -1, got " + std::to_string(ps));
  const rtnn::Shape& s = np_.shape;
  add_input("u", s.M);
  add_input("error", s.L);
  if (has_learn_) add_input("learn", 1);
  add_output("y", s.L);
  set_direct_feedthrough(0, 0, false);                 // strictly proper in u
  if (has_learn_) set_direct_feedthrough(2, 0, false);  // w(k) gates the learning at k+1
  set_discrete_state_size(State::size(s));
  set_work_size(rtnn::Net::size(s) + 1 + rtnn::Scratch::size(s));
  set_sample_time(SampleTime::discrete(np_.period, np_.offset));
}

void RtnnController::initialize(Vector, Vector xd0) const {
  xd0.setZero();  // w(−1) = 0: nothing to learn from at k = 0
  xd0.head(np_.initial.size()) = np_.initial;
}

void RtnnController::output(const BlockContext& ctx) const {
  const rtnn::Shape& sh = np_.shape;
  const int net_size = rtnn::Net::size(sh);
  double* const xd = const_cast<double*>(ctx.xd().data());  // read only
  const State st(xd, sh);
  double* const wk = ctx.work().data();
  double& learnt = wk[net_size];
  rtnn::Scratch sc(wk + net_size + 1, sh);
  learnt = st.w1 > 0.0 ? 1.0 : 0.0;
  if (st.w1 > 0.0) {
    std::copy_n(xd, net_size, wk);
    rtnn::Net next(wk, sh);
    sc.Z = st.Z1;  // the snapshot of hit k−1: forward at X(k−1), with C as it still is
    sc.Y = st.Y1;
    const ConstVector e = ctx.in(1);
    for (int l = 0; l < sh.L; ++l) sc.E[l] = (sign_ * st.w1) * e[l];
    rtnn::backprop(st.net, st.X2, st.U2, sc);
    rtnn::apply(next, sc, np_.eta, np_.alpha, np_.J_max);
  }
  const rtnn::Net net(st.w1 > 0.0 ? wk : xd, sh);  // the weights from now on
  rtnn::forward(net, st.X, sc);
  ctx.out(0) = sc.Y;
}

void RtnnController::update(const BlockContext& ctx, Vector xd) const {
  const rtnn::Shape& sh = np_.shape;
  const int net_size = rtnn::Net::size(sh);
  const double* const wk = ctx.work().data();
  if (wk[net_size] != 0.0) std::copy_n(wk, net_size, xd.data());  // the weights learnt at this hit
  State st(xd.data(), sh);
  st.X2 = st.X1;
  st.U2 = st.U1;
  rtnn::advance(st.net, st.X, st.X1, ctx.in(0), st.U1);
  st.w1 = has_learn_ ? ctx.in_scalar(2) : 1.0;
  const rtnn::Scratch sc(const_cast<double*>(wk) + net_size + 1, sh);  // output()'s forward at X(k)
  st.Z1 = sc.Z;
  st.Y1 = sc.Y;
}

namespace {
void register_controller(Registry& registry, const std::string& type, double error_sign, const std::string& role) {
  BlockTypeInfo info;
  info.type = type;
  info.category = "neural";
  info.doc =
      role +
      " neural controller of the direct adaptive scheme (SPEC S9): an RTNN, y(k) = tanh(C tanh X(k)), "
      "X(k+1) = J.X(k) + B u(k). At each hit, when the rule weight w stored at the previous hit is > 0, it first "
      "learns (eqs. 5-9) from the snapshot of that hit, the one that produced the previous control, with output "
      "error E = " +
      std::string(error_sign > 0 ? "+" : "-") +
      "plant_sign * w * error (the control law is U = -N_FB + N_FF; the known sign of the plant gain replaces "
      "the identifier's Jacobian, S9.3). Initial weights: drawn (seed, stream) or loaded (initial_weights).";
  info.inputs = {{"u", "M", role == "Feedback" ? "the identifier's corrected state X^ (normalised)"
                                               : "the normalised reference r_n"},
                 {"error", "L", "control error e_c(k) = r_n(k) - y_n(k)"},
                 {"learn", "1", "optional: this controller's rule weight w(k) in today's control; it learns at the "
                                "next hit, scaled by it, only when w > 0; absent: 1"}};
  info.outputs = {{"y", "L", "network output N(k), after this hit's learning"}};
  info.params = rtnn::network_param_specs({0.0, 0.99, -0.5, 0.5, -0.5, 0.5}, role == "Feedback" ? 5 : 1);
  info.params.push_back(param("plant_sign", ParamType::Number).def(1.0)
                            .doc("known sign (+1 or -1) of the plant's input-output gain, dy/du"));
  info.factory = [error_sign](const BlockConfig& c) -> std::unique_ptr<Block> {
    return std::make_unique<RtnnController>(c, error_sign);
  };
  registry.add(std::move(info));
}
}  // namespace

void register_fb_controller(Registry& registry) { register_controller(registry, "fb_controller", -1.0, "Feedback"); }
void register_ff_controller(Registry& registry) { register_controller(registry, "ff_controller", +1.0, "Feedforward"); }

}  // namespace blockflow::blocks
