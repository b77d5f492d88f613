#include "dormand_prince.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "blockflow/errors.h"

namespace blockflow::solvers {

namespace {
// Butcher tableau.
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561, a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176, a65 = -5103.0 / 18656;
constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784, b6 = 11.0 / 84;
// b - b*, where b* is the embedded 4th-order solution.
constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200, e6 = 22.0 / 525,
                 e7 = -1.0 / 40;
}  // namespace

DormandPrince::DormandPrince(const SimulationSettings& s)
    : rtol_(s.rtol), atol_(s.atol), max_step_(s.max_step), min_step_(s.min_step), h_(s.initial_step) {}

void DormandPrince::resize(int n) {
  for (Eigen::VectorXd* v : {&k1_, &k2_, &k3_, &k4_, &k5_, &k6_, &k7_, &y_, &x5_, &err_}) v->setZero(n);
}

namespace {
// sqrt(mean(r_i^2)) without overflow or underflow in the squares: scaled by the largest |r_i|.
// Infinite when an r_i is.
double rms(const Eigen::ArrayXd& r) {
  const double big = r.abs().maxCoeff();
  if (!(big > 0.0) || !std::isfinite(big)) return big;
  return big * std::sqrt((r / big).square().mean());
}
}  // namespace

// Hairer's starting step (Solving ODEs I, II.4): h0 = 0.01 ||x|| / ||f(x)||, refined by one
// Euler step's estimate of the second derivative. Never below min_step: a derivative too large
// for the tolerances (the norms overflow) starts at min_step, and the error test decides.
double DormandPrince::initial_step(OdeSystem& f, double t, const Eigen::VectorXd& x) {
  const Eigen::ArrayXd scale = atol_ + rtol_ * x.array().abs();
  f.derivatives(t, x, k1_);
  const double d0 = rms(x.array() / scale);
  const double d1 = rms(k1_.array() / scale);
  double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
  h0 = std::max(std::min(h0, max_step_), min_step_);
  y_ = x + h0 * k1_;
  f.derivatives(t + h0, y_, k2_);
  const double d2 = rms((k2_ - k1_).array() / scale) / h0;
  const double m = std::max(d1, d2);
  const double h1 = m <= 1e-15 ? std::max(1e-6, h0 * 1e-3) : std::pow(0.01 / m, 1.0 / 5.0);
  const double h = std::min({100 * h0, h1, max_step_});
  return h >= min_step_ ? h : min_step_;  // also when h is NaN (a NaN derivative)
}

double DormandPrince::step(OdeSystem& f, double t, double t_target, Eigen::VectorXd& x) {
  const double remaining = t_target - t;
  // What counts as no more than max_step: t_target - t carries the rounding of both times (a few
  // ulps of t, 2e-15 s near t = 10), so a span of max_step between grid times may come out a
  // hair longer; taken as max_step, it is one step, not two halves.
  const double slack = std::max(1e-12 * remaining, 8.0 * std::numeric_limits<double>::epsilon() * std::fabs(t_target));
  if (x.size() == 0) {
    // No state: nothing to control; advance by max_step.
    return remaining <= max_step_ + slack ? t_target : t + max_step_;
  }
  if (h_ <= 0.0) h_ = initial_step(f, t, x);
  while (true) {
    double h = std::min(h_, max_step_);
    bool lands = false;
    if (h >= remaining - slack) {
      h = remaining;
      lands = true;
    } else if (remaining <= 1.01 * h) {
      // What this step would leave is a sliver (the rounding of t + h alone can leave 1e-15 s):
      // stretch it by at most 1 % to land, or, where that would pass max_step, take half the
      // way now (the next step lands). A rejected stretched step retries at most 0.9 of it,
      // which leaves more than a sliver: no step is retried unchanged.
      if (remaining <= max_step_ + slack) {
        h = remaining;
        lands = true;
      } else {
        h = 0.5 * remaining;
      }
    } else if (!(t + h > t)) {
      std::ostringstream os;
      os.precision(17);
      os << "dopri45's step " << h << " s no longer moves t = " << t
         << " s (below its resolution); raise min_step, or loosen the tolerances";
      throw RunError("solver.min_step", os.str());
    }
    f.derivatives(t, x, k1_);
    y_ = x + h * (a21 * k1_);
    f.derivatives(t + c2 * h, y_, k2_);
    y_ = x + h * (a31 * k1_ + a32 * k2_);
    f.derivatives(t + c3 * h, y_, k3_);
    y_ = x + h * (a41 * k1_ + a42 * k2_ + a43 * k3_);
    f.derivatives(t + c4 * h, y_, k4_);
    y_ = x + h * (a51 * k1_ + a52 * k2_ + a53 * k3_ + a54 * k4_);
    f.derivatives(t + c5 * h, y_, k5_);
    y_ = x + h * (a61 * k1_ + a62 * k2_ + a63 * k3_ + a64 * k4_ + a65 * k5_);
    f.derivatives(t + h, y_, k6_);
    x5_ = x + h * (b1 * k1_ + b3 * k3_ + b4 * k4_ + b5 * k5_ + b6 * k6_);
    f.derivatives(t + h, x5_, k7_);
    err_ = h * (e1 * k1_ + e3 * k3_ + e4 * k4_ + e5 * k5_ + e6 * k6_ + e7 * k7_);
    double sum = 0.0;  // written out: no temporaries in the step loop
    for (Eigen::Index i = 0; i < x.size(); ++i) {
      const double sc = atol_ + rtol_ * std::max(std::fabs(x[i]), std::fabs(x5_[i]));
      sum += (err_[i] / sc) * (err_[i] / sc);
    }
    const double err = std::sqrt(sum / static_cast<double>(x.size()));
    const bool finite = std::isfinite(err);
    const double factor = !finite ? 0.2 : err == 0.0 ? 5.0 : std::clamp(0.9 * std::pow(err, -0.2), 0.2, 5.0);
    if (finite && err <= 1.0) {
      x = x5_;
      const double proposed = h * factor;
      h_ = lands ? std::max(h_, proposed) : proposed;
      return lands ? t_target : t + h;
    }
    h_ = h * factor;
    if (h_ < min_step_) {
      std::ostringstream os;
      os.precision(10);
      os << "dopri45 cannot meet rtol " << rtol_ << ", atol " << atol_ << " at t = " << t << " s: the step fell to "
         << h_ << " s, below min_step " << min_step_
         << " s (a discontinuity the solver cannot resolve, a stiff system, or a diverging state); loosen the "
            "tolerances, lower min_step, or use a fixed-step solver";
      throw RunError("solver.min_step", os.str());
    }
  }
}

}  // namespace blockflow::solvers
