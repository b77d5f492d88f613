#pragma once
// indirect_control: the indirect adaptive law of the paper's eq. (14) (SPEC §S10), for one local
// model: the control that makes the model's one-step prediction y(k+1) ≈ vf + g u(k) reach the
// desired next output
//
//   y*(k+1) = r(k+1) − γ (r(k) − ŷ(k))        so that e(k+1) = γ e(k), e = r − ŷ
//
//   law = "tangent" (eq. 14′):  u = (atanh(clip(y*, ±y_clip)) − vf) / g
//   law = "linear"  (eq. 14):   u = (y* − vf) / g
//   with g replaced by g_min·sgn(g) when |g| < g_min (sgn(0) = +1).
//
//   inputs: r_next (1) r(k+1), r (1) r(k), y (1) the model output ŷ(k), g (1), vf (1)
//           (all normalised; g and vf from an rtnn_identifier with prediction = law)
//   outputs: u (1) the normalised control, g (1) the gain used after the guard
//   rate: inherited, direct feedthrough. Single input, single output (M = L = 1).
//
// γ's sign: the paper prints "+γ[r − Y]" with γ = 0.5, which makes e(k+1) = −γ e(k) and
// alternates sign every sample; the spec uses −γ (§S10). The printed form is gamma = −0.5.
#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class IndirectControl final : public Block {
 public:
  explicit IndirectControl(const Params& params);
  void output(const BlockContext& ctx) const override;

 private:
  bool tangent_;
  double gamma_, g_min_, y_clip_;
};

}  // namespace blockflow::blocks
