#pragma once
// Armature-controlled DC motor, the plant of Baruch et al. (2005), eqs. (15)-(16) as corrected
// in the project's SPEC §S1 (the OCR lost the derivative dots and moved terms across).
//
//   input:  voltage (1)            e_a, V
//           engagement (1)         only when JL > 0 or TL != 0: s = +1 / -1 while the gear is
//                                  engaged moving up / down, 0 inside the backlash dead band
//                                  (the `mode` output of a backlash block)
//   output: theta (1) rad, omega (1) rad/s, current (1) A     (no direct feedthrough)
//   continuous state: x = [i_a, omega_m, theta_m], x(0) = `initial` (default 0)
//
//   eq. (15)  La di_a/dt      = e_a - Ra i_a - Kb omega_m
//   eq. (16)  J_eq domega_m/dt = Ki i_a - Bm omega_m - lambda^2 TL s
//             dtheta_m/dt     = omega_m
//             J_eq = Jm + lambda^2 JL |s|       (the load's inertia counts only while engaged)
//
//   params: La 0.055 H, Ra 7.56 Ohm, Kb 3.475 V s/rad, Ki N m/A (default: = Kb, as in SI units),
//           Jm 0.068 kg m^2, Bm 0.03475 N m s/rad, gear_ratio lambda = N1/N2 (1),
//           JL kg m^2 (0: load inertia seen through the gear, m J_L of SPEC §S1),
//           TL N m (0: load torque)
//
// With JL = TL = 0 (the paper's nominal case) the motor is linear and the backlash acts only on
// the output angle; the engagement input then does not exist.
#include "blockflow/block.h"
#include "blockflow/params.h"
#include "kernels/dc_motor_kernel.h"

namespace blockflow::blocks {

class DcMotor final : public Block {
 public:
  explicit DcMotor(const Params& params);
  void initialize(Vector x0, Vector xd0) const override;
  void output(const BlockContext& ctx) const override;
  void derivatives(const BlockContext& ctx, Vector xdot) const override;
  bool emit_code(CodePhase phase, CodeWriter& w) const override;

 private:
  kernels::DcMotorParams p_;  // the equations' constants (kernels/dc_motor_kernel.h)
  Eigen::Vector3d initial_;   // [i_a, omega_m, theta_m] at t = 0
};

}  // namespace blockflow::blocks
