#include "baseline_open_loop.h"

#include <cmath>

namespace blockflow::bench {

long long OpenLoopSettings::periods() const { return static_cast<long long>(std::ceil(t_end / Tm - 1e-9)); }

namespace {
template <class P>
void run_open_loop(const OpenLoopSettings& s, double* rows) {
  P plant(s.motor, s.gear);
  const long long n = s.periods();
  const double h = s.Tm / s.nsub;
  for (long long k = 0; k < n; ++k) {
    const double t = sample_time(k, s.Tm);
    const double e_a = s.amplitude * std::sin(s.frequency * t);  // the zero-order hold's sample
    rows[3 * k] = t;
    rows[3 * k + 1] = plant.theta_motor();
    rows[3 * k + 2] = plant.theta_load();
    plant.advance(e_a, h, s.nsub);
  }
}
}  // namespace

void run_open_loop_baseline(const OpenLoopSettings& s, double* rows) { run_open_loop<Plant>(s, rows); }

void run_open_loop_scalar_baseline(const OpenLoopSettings& s, double* rows) { run_open_loop<ScalarPlant>(s, rows); }

}  // namespace blockflow::bench
