#pragma once
// Gear backlash: the play operator of Tao & Kokotovic, Baruch et al. (2005) eqs. (17)-(18)
// as corrected in SPEC §S2 (the OCR dropped the dots: the conditions are on the direction of
// motion, not on the signs of the angles).
//
//   input:  u (1)     driving angle (the motor angle theta_m)
//   output: y (1)     driven angle (the load angle theta_L)
//           mode (1)  +1 engaged moving up, -1 engaged moving down, 0 inside the dead band
//   discrete state: [y, mode], y(0) = initial, mode(0) = 0        sample time: continuous
//
//     up = m (u - CR),  dn = m (u - CL)
//     eq. (17)  up > y_prev:  y = up, mode = +1
//     eq. (18)  dn < y_prev:  y = dn, mode = -1
//               otherwise:    y = y_prev, mode = 0     (held inside the dead band)
//     tie rule: not moved but still on the edge engaged on (up = y_prev after mode +1, dn =
//     y_prev after mode -1): the mode is kept
//
//   params: m (slope, > 0, default 1), CR (right edge, default 0.5), CL (left edge, < CR,
//           default -0.5), initial (y at t = 0, default 0); CR and CL in the units of u
//
// A hysteresis has memory in continuous time. The block is continuous with discrete state:
// the engine calls update() after every accepted solver step (every major step), so the
// memory y_prev follows the motor at the solver's resolution, not only at the control ticks,
// and the output does not depend on the control period. During a solver step's stages the
// operator is applied against the memory of the step's start.
//
// With m = 1 it equals Simulink's and Xcos's Backlash block with dead-band width CR - CL,
// centred at (CR + CL)/2, and initial output `initial`.
#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class Backlash final : public Block {
 public:
  explicit Backlash(const Params& params);
  void initialize(Vector x0, Vector xd0) const override;
  void output(const BlockContext& ctx) const override;
  void update(const BlockContext& ctx, Vector xd) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;

 private:
  double m_, CR_, CL_, initial_;
};

}  // namespace blockflow::blocks
