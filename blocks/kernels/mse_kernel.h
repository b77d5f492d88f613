#pragma once
// The mse block's window test and percentage as inline functions of plain numbers. Mse's methods
// call them, and compiled mode pastes this file's text into the code it generates, so both
// compute the same. The standard library only: the generated code is compiled without the build
// tree.
#include <algorithm>
#include <cmath>

namespace blockflow::kernels {

// 100 num / den, or 0 before anything was summed.
inline double mse_percent(double num, double den) { return den > 0.0 ? 100.0 * num / den : 0.0; }

// Whether t lies in [from, to), with a slack of 1e-9 max(1, |t|) against rounding.
inline bool mse_in_window(double from, double to, double t) {
  const auto slack = [](double v) { return 1e-9 * std::max(1.0, std::fabs(v)); };
  return t >= from - slack(from) && (std::isinf(to) || t < to - slack(to));
}

}  // namespace blockflow::kernels
