#pragma once
// fb_controller and ff_controller: the paper's neural controllers of the direct scheme (SPEC
// §S9), one RTNN each, learning online from the control error. One class, two types: they differ
// only in the sign with which the error enters their BP (U = −N_FB + N_FF, §S9.3).
//
//   inputs:  u (M)       the network input: FB, the identifier's corrected state X̂ (N of it);
//                        FF, the normalised reference. No direct feedthrough.
//            error (L)   the control error e_c(k) = r_n(k) − y_n(k)
//            learn (1)   optional: this controller's rule weight w(k) in the control now; absent: 1
//   output:  y (L)       N(k) = tanh(C tanh X(k)), after this hit's learning
//   rate: discrete {period, offset}
//
// At hit k, if the weight w(k−1) stored at the previous hit is > 0, the network learns from the
// error through the snapshot of hit k−1, the one that produced the previous control:
// E = s·w(k−1)·e_c(k) with s = +plant_sign (ff) or −plant_sign (fb), Z = tanh X(k−1),
// Y = tanh(C Z), and X(k−2), u(k−2) as the values that produced X(k−1) (eqs. 5–9). The sign of
// the plant's input-output gain stands in for the tiny, unreliable identifier Jacobian (§S9.3).
// Then y = tanh(C tanh X(k)). update: X(k+1) = J ⊙ X(k) + B u(k); the snapshot moves on.
#include "blockflow/block.h"
#include "blockflow/registry.h"
#include "neural/network_params.h"

namespace blockflow::blocks {

class RtnnController final : public Block {
 public:
  // `specialised_kernels`: run a copy of the arithmetic compiled for the network's size when
  // there is one (rtnn_kernels.h); false forces the generic copy (the tests compare the two).
  RtnnController(const BlockConfig& config, double error_sign, bool specialised_kernels = true);
  void initialize(Vector x0, Vector xd0) const override;
  void output(const BlockContext& ctx) const override;
  void update(const BlockContext& ctx, Vector xd) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;
  bool specialised() const;  // runs a size-specialised copy

  // What the arithmetic reads, and the copy of it this block runs.
  using Learning = rtnn::ControllerLearning;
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
