#include "neural/rtnn_controller.h"

#include <algorithm>
#include <utility>

#include "blockflow/codegen.h"
#include "builtin_blocks.h"
#include "neural/rtnn_kernels.h"

namespace blockflow::blocks {

// Discrete state: Net | X(k) (N) | X(k−1) (N) | X(k−2) (N) | u(k−1) (M) | u(k−2) (M) | w(k−1) |
// Z(k−1) (N) | Y(k−1) (L), as it stands at the start of hit k: Z(k−1), Y(k−1) are the forward
// values of hit k−1 (its snapshot, SPEC §S9.3), kept so that learning at hit k need not compute
// them again. Work, what output() leaves for update(): the net as learnt at this hit (when it
// learnt) | 1 if it learnt, else 0 | Z (N) | Y (L) | E (L) | δ (L) | R (N) | the corrections
// (weights()). output() reads the state and never writes it.
namespace {
// The kernel (kernels/rtnn_kernel.h) through the block's BlockContext, as a table pick_kernel
// chooses from.
// Named after the block, not a name both blocks' files use: pick_kernel<Entry> instantiated in
// two files with two anonymous-namespace Entry templates mangles alike, and an unoptimised
// build (the sanitizers') linked one file's instantiation into both blocks.
template <class D>
struct ControllerEntry {
  static void output(const RtnnController::Learning& p, const BlockContext& ctx) {
    rtnn::ControllerKernel<D>::output(p, ctx.xd().data(), ctx.work().data(), rtnn::ContextIo{ctx});
  }
  static void update(const RtnnController::Learning& p, const BlockContext& ctx, Vector state) {
    rtnn::ControllerKernel<D>::update(p, ctx.work().data(), state.data(), rtnn::ContextIo{ctx});
  }
  static constexpr RtnnController::Kernels value{&output, &update};
};
}  // namespace

RtnnController::RtnnController(const BlockConfig& config, double error_sign, bool specialised_kernels)
    : np_(rtnn::read_network_params(config)),
      learning_{np_.shape, np_.eta, np_.alpha, np_.J_max, error_sign * config.params.number("plant_sign"),
                std::find(config.connected_inputs.begin(), config.connected_inputs.end(), "learn") !=
                    config.connected_inputs.end()},
      kernels_(rtnn::pick_kernel<ControllerEntry>(np_.shape, specialised_kernels)) {
  const double ps = config.params.number("plant_sign");
  if (ps != 1.0 && ps != -1.0) throw ParamError("plant_sign", "expected exactly +1 or -1, got " + nlohmann::json(ps).dump());
  const rtnn::Shape& s = np_.shape;
  const rtnn::ControllerLayout<rtnn::GenericDims> at{rtnn::GenericDims(s)};
  add_input("u", s.M);
  add_input("error", s.L);
  if (learning_.has_learn) add_input("learn", 1);
  add_output("y", s.L);
  set_direct_feedthrough(0, 0, false);                          // strictly proper in u
  if (learning_.has_learn) set_direct_feedthrough(2, 0, false);  // w(k) gates the learning at k+1
  set_discrete_state_size(at.state_size());
  set_work_size(at.work_size());
  set_sample_time(np_.sample_time);
}

void RtnnController::initialize(Vector, Vector xd0) const {
  xd0.setZero();  // w(−1) = 0: nothing to learn from at k = 0
  xd0.head(np_.initial.size()) = np_.initial;
}

void RtnnController::output(const BlockContext& ctx) const { kernels_.output(learning_, ctx); }

void RtnnController::update(const BlockContext& ctx, Vector xd) const { kernels_.update(learning_, ctx, xd); }

bool RtnnController::specialised() const { return kernels_.output != Kernels(ControllerEntry<rtnn::GenericDims>::value).output; }

// Compiled mode: the same kernel (kernels/rtnn_kernel.h) with the sizes and the learning
// constants written in; any size runs the copy compiled for it, which computes what the
// generic one does to the bit.
bool RtnnController::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase == CodePhase::Derivatives) return false;
  const rtnn::Shape& s = learning_.shape;
  const Learning& p = learning_;
  const auto n = [](double v) { return CodeWriter::number(v); };
  rtnn::emit_kernel_call(w, phase == CodePhase::Output, "ControllerKernel", s, "ControllerLearning",
                         "{{" + std::to_string(s.M) + ", " + std::to_string(s.N) + ", " +
                          std::to_string(s.L) + "}, " + n(p.eta) + ", " + n(p.alpha) + ", " + n(p.J_max) + ", " + n(p.sign) + ", " +
                          (p.has_learn ? "true" : "false") + "}", num_inputs(), 1);
  return true;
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
