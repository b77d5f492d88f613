#include "neural/rtnn_identifier.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "blockflow/codegen.h"
#include "builtin_blocks.h"
#include "neural/rtnn_kernels.h"

namespace blockflow::blocks {

// Discrete state: Net | X (N) | X_prev (N) | U_prev (M).
// Work, what output() leaves for update(): the net as learnt at this hit (when it learnt) | X̂ (N)
// | 1 if it learnt, else 0 | Z (N) | Y (L) | E (L) | δ (L) | R (N) | the corrections (weights())
// | X_f (N). output() reads the state and never writes it; update() copies the learnt net back
// only when there is one.
namespace {
// The kernel (kernels/rtnn_kernel.h) through the block's BlockContext, as a table pick_kernel
// chooses from.
// Named after the block, not a name both blocks' files use: pick_kernel<Entry> instantiated in
// two files with two anonymous-namespace Entry templates mangles alike, and an unoptimised
// build (the sanitizers') linked one file's instantiation into both blocks.
template <class D>
struct IdentifierEntry {
  static void output(const RtnnIdentifier::Learning& p, const BlockContext& ctx) {
    rtnn::IdentifierKernel<D>::output(p, ctx.xd().data(), ctx.work().data(), rtnn::ContextIo{ctx});
  }
  static void update(const RtnnIdentifier::Learning& p, const BlockContext& ctx, Vector state) {
    rtnn::IdentifierKernel<D>::update(p, ctx.work().data(), state.data(), rtnn::ContextIo{ctx});
  }
  static constexpr RtnnIdentifier::Kernels value{&output, &update};
};
}  // namespace

RtnnIdentifier::RtnnIdentifier(const BlockConfig& config, bool specialised_kernels)
    : np_(rtnn::read_network_params(config)),
      learning_{np_.shape,
                np_.eta,
                np_.alpha,
                np_.J_max,
                config.params.number("eta_x"),
                config.params.string("prediction") == "linear",
                std::find(config.connected_inputs.begin(), config.connected_inputs.end(), "learn") !=
                    config.connected_inputs.end(),
                config.output_connected("g") || config.output_connected("vf")},
      kernels_(rtnn::pick_kernel<IdentifierEntry>(np_.shape, specialised_kernels)) {
  const rtnn::Shape& s = np_.shape;
  const rtnn::IdentifierLayout<rtnn::GenericDims> at{rtnn::GenericDims(s)};
  add_input("u", s.M);
  add_input("target", s.L);
  if (learning_.has_learn) add_input("learn", 1);
  add_output("y", s.L);
  add_output("x", s.N);
  add_output("g", s.L * s.M);
  add_output("vf", s.L);
  add_output("prediction", s.L);
  for (int o = 0; o < num_outputs(); ++o) set_direct_feedthrough(0, o, false);  // strictly proper in u
  set_discrete_state_size(at.state_size());
  set_work_size(at.work_size());
  set_sample_time(np_.sample_time);
}

void RtnnIdentifier::initialize(Vector, Vector xd0) const {
  xd0.setZero();
  xd0.head(np_.initial.size()) = np_.initial;
}

void RtnnIdentifier::output(const BlockContext& ctx) const { kernels_.output(learning_, ctx); }

void RtnnIdentifier::update(const BlockContext& ctx, Vector xd) const { kernels_.update(learning_, ctx, xd); }

bool RtnnIdentifier::specialised() const { return kernels_.output != Kernels(IdentifierEntry<rtnn::GenericDims>::value).output; }

// Compiled mode: the same kernel (kernels/rtnn_kernel.h) with the sizes and the learning
// constants written in; any size runs the copy compiled for it, which computes what the
// generic one does to the bit.
bool RtnnIdentifier::emit_code(CodePhase phase, CodeWriter& w) const {
  if (phase == CodePhase::Derivatives) return false;
  const rtnn::Shape& s = learning_.shape;
  const Learning& p = learning_;
  const auto n = [](double v) { return CodeWriter::number(v); };
  rtnn::emit_kernel_call(w, phase == CodePhase::Output, "IdentifierKernel", s, "IdentifierLearning",
                         "{{" + std::to_string(s.M) + ", " + std::to_string(s.N) + ", " +
                          std::to_string(s.L) + "}, " + n(p.eta) + ", " + n(p.alpha) + ", " + n(p.J_max) + ", " + n(p.eta_x) + ", " +
                          (p.linear_prediction ? "true" : "false") + ", " + (p.has_learn ? "true" : "false") + ", " +
                          (p.predicts ? "true" : "false") + "}", num_inputs(), 5);
  return true;
}

void register_rtnn_identifier(Registry& registry) {
  BlockTypeInfo info;
  info.type = "rtnn_identifier";
  info.category = "neural";
  info.doc =
      "One local model of the RTNN multi-model identifier (SPEC S5-S8): X(k+1) = J.X^(k) + B u(k), "
      "y = tanh(C tanh X). At each hit: forward at X(k); E = target - y; when the rule weight w = learn > 0 the "
      "weights learn by backpropagation with momentum (eqs. 5-9, the corrections from E times w); the state is always corrected, "
      "X^ = X + eta_x R (S7); y and x are then recomputed from X^ with the new weights. g and vf give the one-step "
      "prediction for the indirect law, linear in u(k): tangent-linear (prediction = tangent: vf = C tanh(J.X^), "
      "g = C diag(1 - tanh^2(J.X^)) B, and vf + g u(k) ~ atanh y(k+1), the value inside the output tanh) or as eq. 14 "
      "prints it (linear: vf = C J X^, g = C B, vf + g u(k) ~ y(k+1)). Initial weights: "
      "drawn (seed, stream; see docs/neural.md#initial-weights) or loaded (initial_weights); momentum memories "
      "and states start at 0.";
  info.inputs = {{"u", "M", "model input u(k) (normalised); no direct feedthrough"},
                 {"target", "L", "measured plant output T(k) (normalised)"},
                 {"learn", "1", "optional: fuzzy rule weight w(k), normally in [0, 1]: learns only when w > 0, the step scaled by w; absent: 1"}};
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
