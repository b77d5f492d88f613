#pragma once
// rtnn_identifier: one local model of the paper's RTNN multi-model identifier (SPEC §S5–S8).
//
//   inputs:  u (M)        the plant input the model is driven with (normalised), no feedthrough
//            target (L)   the measured plant output T(k) (normalised)
//            learn (1)    optional: the fuzzy rule weight w(k) of this local model; absent: 1
//   outputs: y (L)        ŷ(k) after the state correction, with the weights as just updated
//            x (N)        the corrected state X̂(k)
//            g (L×M)      tangent-linear one-step input gain, see below
//            vf (L)       free response, see below
//            prediction (L) the one-step prediction ŷ(k|k−1) = tanh(C tanh X(k)), before the
//                         correction: what the model predicted from data up to k−1
//   rate: discrete {period, offset}
//
// At each hit k: forward at X(k); E = T − Y; if w > 0 the weights learn (eqs. 5–9 with E·w;
// X(k−1) is the previous corrected state, U(k−1) the previous input); always the state is
// corrected along the same gradient, X̂ = X + η_x R (R from E, with C before the update; §S7);
// ŷ = tanh(C tanh X̂). Then, for the indirect law (§S10), with prediction = "tangent":
// X_f = J ⊙ X̂, Z_f = tanh X_f, vf = C Z_f, g = C diag(1 − Z_f²) B; with prediction = "linear"
// (eq. 14 as printed, tanh taken as the identity): vf = C (J ⊙ X̂), g = C B.
// update: X(k+1) = J ⊙ X̂(k) + B u(k).
#include "blockflow/block.h"
#include "blockflow/registry.h"
#include "neural/network_params.h"

namespace blockflow::blocks {

class RtnnIdentifier final : public Block {
 public:
  // `specialised_kernels`: run a copy of the arithmetic compiled for the network's size when
  // there is one (rtnn_kernels.h); false forces the generic copy (the tests compare the two).
  explicit RtnnIdentifier(const BlockConfig& config, bool specialised_kernels = true);
  void initialize(Vector x0, Vector xd0) const override;
  void output(const BlockContext& ctx) const override;
  void update(const BlockContext& ctx, Vector xd) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
  bool specialised() const;  // runs a size-specialised copy

  // What the arithmetic reads, and the copy of it this block runs.
  using Learning = rtnn::IdentifierLearning;
  struct Kernels {
    void (*output)(const Learning&, const BlockContext&);
    void (*update)(const Learning&, const BlockContext&, Vector);
  };

 private:
  rtnn::NetworkParams np_;
  Learning learning_;
  Kernels kernels_;
};

}  // namespace blockflow::blocks
