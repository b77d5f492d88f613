#pragma once
// Baseline (a): the open-loop plant of diagrams/dc_motor_open_loop.json written by hand.
//
//   e_a(t_k) = 20 sin(t_k)              sampled and held over [t_k, t_k+1), t_k = k Tm, Tm = 0.01 s
//   motor + backlash                     baseline_plant.h: 10 RK4 steps of 1 ms per Tm
//   record (t_k, theta_m(t_k), theta_L(t_k)) for every t_k < t_end
//
// The same work as the engine running the diagram: one row per control period into memory
// that the caller owns (`rows`, 3 values each, sized by the caller).
#include <vector>

#include "baseline_plant.h"

namespace blockflow::bench {

struct OpenLoopSettings {
  double t_end = 500.0, Tm = 0.01, amplitude = 20.0, frequency = 1.0;
  int nsub = 10;  // RK4 steps per Tm (the diagram's max_step 0.001 s)
  MotorParams motor;
  BacklashParams gear;
  // Control periods in [0, t_end): rows the run writes.
  long long periods() const;
};

// Runs the plant and writes periods() rows of {t, theta_motor, theta_load} into rows[0 .. 3 periods()).
void run_open_loop_baseline(const OpenLoopSettings& s, double* rows);
// The same with ScalarPlant (baseline_plant.h): the state in three doubles instead of a Vector3d.
void run_open_loop_scalar_baseline(const OpenLoopSettings& s, double* rows);

}  // namespace blockflow::bench
