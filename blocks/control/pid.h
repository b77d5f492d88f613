#pragma once
// Discrete PID controller in parallel form, SPEC §S12 (the paper's comparison baseline).
//
//   inputs: reference (1), measurement (1)    e = reference - measurement
//           or, with error_input = true: error (1)
//   output: u (1)                             rate: discrete {period, offset}, direct feedthrough
//   discrete state: [I, D, e_prev], all 0 at t = 0
//
//   I(k) = I(k-1) + Tm e(k)                                   backward-Euler integral
//   D(k) = a D(k-1) + (1 - a) (e(k) - e(k-1)) / Tm,  a = Nf / (Nf + Tm)   filtered difference
//   u(k) = Kp e(k) + Ki I(k) + Kd D(k)                        then clipped to [lower, upper]
//
//   params: Kp (V/rad, or output per input unit), Ki (1/s times that), Kd (s times that),
//           Nf (s, derivative filter time constant, 0: unfiltered), period Tm (s), offset (s),
//           lower, upper (optional output limits), error_input (boolean)
//
// Anti-windup by clamping (conditional integration, as Simulink's Discrete PID Controller
// offers): when the output is clipped and the error would drive the integral further into the
// limit, the integral keeps its previous value. e(-1) = 0, so a nonzero first error gives a
// derivative kick, as a PID whose states start at zero does.
#include <optional>

#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class Pid final : public Block {
 public:
  explicit Pid(const Params& params);
  void output(const BlockContext& ctx) const override;
  void update(const BlockContext& ctx, Vector xd) const override;

 private:
  struct Step {
    double u, I, D;
  };
  Step step(const BlockContext& ctx) const;
  double Kp_, Ki_, Kd_, Tm_, a_;
  std::optional<double> lower_, upper_;
  bool error_input_;
};

}  // namespace blockflow::blocks
