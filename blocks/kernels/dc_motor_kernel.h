#pragma once
// The DC motor's equations (Baruch et al. 2005, eqs. 15-16, as corrected in SPEC S1) as an
// inline function of plain numbers. DcMotor::derivatives calls it, and compiled mode pastes this
// file's text into the code it generates (CodeWriter::prelude), so both compute the same.
// The standard library only: the generated code is compiled without the build tree.
#include <cmath>

namespace blockflow::kernels {

struct DcMotorParams {
  double La, Ra, Kb, Ki, Jm, Bm, lambda, JL, TL;
  bool coupled;  // JL or TL in use: the engagement s is read
};

// xdot = [di/dt, domega/dt, dtheta/dt] at current ia, speed omega, voltage ea, engagement s.
// False, with xdot untouched, when s is not -1, 0 or +1 (a miswired signal).
inline bool dc_motor_derivatives(const DcMotorParams& p, double ia, double omega, double ea, double s, double* xdot) {
  double J = p.Jm, load = 0.0;
  if (p.coupled) {
    if (s != 0.0 && s != 1.0 && s != -1.0) return false;
    J += p.lambda * p.lambda * p.JL * std::fabs(s);
    load = p.lambda * p.lambda * p.TL * s;
  }
  xdot[0] = (ea - p.Ra * ia - p.Kb * omega) / p.La;  // eq. (15)
  xdot[1] = (p.Ki * ia - p.Bm * omega - load) / J;   // eq. (16)
  xdot[2] = omega;
  return true;
}

}  // namespace blockflow::kernels
