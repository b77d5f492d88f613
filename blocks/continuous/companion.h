#pragma once
// A single-input single-output rational transfer function b(p) / a(p), coefficients in
// descending powers of p (s for transfer_function, z for discrete_transfer_function), in
// controllable canonical form (the form MATLAB's tf2ss documents, with the states in reverse
// order): for n = deg a, a normalised to a_0 = 1 and b padded on the left to n + 1 entries,
//
//   p x_i = x_(i+1)                                 i = 0 ... n-2
//   p x_(n-1) = u - a_n x_0 - a_(n-1) x_1 - ... - a_1 x_(n-1)
//   y = sum_i (b_(n-i) - a_(n-i) b_0) x_i + b_0 u
//
// where p x is x' for the continuous block and x[k+1] for the discrete one. Not a block.
#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "block_util.h"
#include "blockflow/errors.h"

namespace blockflow::blocks {

struct Companion {
  Eigen::VectorXd a;  // a_1 ... a_n (a_0 = 1 dropped), so a(i - 1) is a_i
  Eigen::VectorXd c;  // c(i) = b_(n-i) - a_(n-i) b_0, i = 0 ... n-1
  double d = 0.0;     // b_0: the direct feedthrough
  int order() const { return static_cast<int>(a.size()); }

  // From the parameters `num` and `den` (vectors; the schema makes them non-empty and finite).
  // Leading zeros of num are dropped; den's leading coefficient must not be 0, and
  // deg num <= deg den (a proper transfer function: an improper one is not realisable).
  static Companion from(const Eigen::VectorXd& num_given, const Eigen::VectorXd& den) {
    if (den(0) == 0.0)
      throw ParamError("den", "expected a nonzero leading coefficient (the highest power first), got " + num(den(0)));
    Eigen::Index lead = 0;
    while (lead + 1 < num_given.size() && num_given(lead) == 0.0) ++lead;
    const Eigen::VectorXd numer = num_given.tail(num_given.size() - lead);
    const Eigen::Index n = den.size() - 1;
    if (numer.size() > den.size())
      throw ParamError("num", "expected at most " + std::to_string(den.size()) +
                                  " coefficients (degree <= the denominator's " + std::to_string(n) +
                                  ": a proper transfer function), got degree " + std::to_string(numer.size() - 1));
    Eigen::VectorXd b = Eigen::VectorXd::Zero(n + 1);
    b.tail(numer.size()) = numer / den(0);
    Companion r;
    r.a = den.tail(n) / den(0);
    r.d = b(0);
    r.c.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) r.c(i) = b(n - i) - r.a(n - 1 - i) * r.d;
    // Normalising by den_0, or the products in c, may overflow (den [1e-320, 1], num [1e308]):
    // refuse it now, not as a NaN at t = 0.
    if (!r.a.allFinite())
      throw ParamError("den", "dividing den by den_0 = " + num(den(0)) +
                                  " overflows; scale den so that den_0 is not so small against the others");
    if (!r.c.allFinite() || !std::isfinite(r.d))
      throw ParamError("num", "num divided by den_0 = " + num(den(0)) +
                                  ", or its products with den, overflow a double: num is too large for this den; "
                                  "scale it down");
    return r;
  }

  // p x (x' or x[k+1]) into `next`, which may be x itself: the last entry is computed from the
  // whole of x first, and the shift reads each x[i + 1] before anything overwrites it.
  void step(const double* x, double u, double* next) const {
    const int n = order();
    double last = u;
    for (int i = 0; i < n; ++i) last -= a(n - 1 - i) * x[i];
    for (int i = 0; i + 1 < n; ++i) next[i] = x[i + 1];
    if (n > 0) next[n - 1] = last;
  }
  // y without the feedthrough term (the caller adds d u when d != 0).
  double state_output(const double* x) const {
    double y = 0.0;
    for (int i = 0; i < order(); ++i) y += c(i) * x[i];
    return y;
  }
};

}  // namespace blockflow::blocks
