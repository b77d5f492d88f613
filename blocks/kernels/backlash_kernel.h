#pragma once
// The backlash's play operator (Baruch et al. 2005, eqs. 17-18, as corrected in SPEC S2; the
// rules in nonlinear/backlash.h) as an inline function of plain numbers. Backlash::output calls
// it, and compiled mode pastes this file's text into the code it generates, so both compute the
// same. The standard library only: the generated code is compiled without the build tree.

namespace blockflow::kernels {

struct BacklashPlay {
  double y, mode;
};

inline BacklashPlay backlash_play(double m, double CR, double CL, double u, double y_prev, double mode_prev) {
  const double up = m * (u - CR);
  const double dn = m * (u - CL);
  if (up > y_prev) return {up, 1.0};   // eq. (17)
  if (dn < y_prev) return {dn, -1.0};  // eq. (18)
  if (mode_prev > 0.0 && up == y_prev) return {y_prev, 1.0};
  if (mode_prev < 0.0 && dn == y_prev) return {y_prev, -1.0};
  return {y_prev, 0.0};
}

}  // namespace blockflow::kernels
