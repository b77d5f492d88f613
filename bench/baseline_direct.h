#pragma once
// Baseline (b): the paper's direct adaptive scheme (Fig. 1) written by hand from SPEC §S1-§S9,
// with no engine: six RTNNs in Eigen fixed-size types, the plant of baseline_plant.h.
//
//   networks (N = 5 states, L = 1 output; SPEC §S5, eqs. 1-4):
//     X(k+1) = J ⊙ X(k) + B U(k),  Z = tanh X,  Y = tanh(C Z)
//     ID-1, ID-2 (M = 1): input u_n = u / Ku, target y_n = y / Ys
//     FB-1, FB-2 (M = 5): input the corrected state X̂ of ID-1, ID-2
//     FF-1, FF-2 (M = 1): input r_n = r / Ys
//   learning (§S6, eqs. 5-9): BP with raw momentum, J clipped to ±0.999 after every update;
//   identifier state correction X̂ = X + eta_x R (§S7); crisp rules: the identifier sign(y)
//   (§S8), the controller pair sign(r) (§S8); controllers learn from their snapshot of the step
//   before with E = ±(r_n − y_n) (§S9.3); u = clip(Ku (−N_FB + N_FF), ±umax) (§S9.1).
//   per step k (§S9.2): identifiers, controller learning, both pairs' forward weighted by the
//   rule (eq. 13; active_pair_only: the active pair's only), u, advance all six,
//   then the plant over [t_k, t_k+1) with u held.
//
// The same work as the engine running diagrams/fig1_direct.json: one row per step of what its
// scopes record (DirectRow), and the three MSE% figures of its mse blocks (§S11).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "baseline_plant.h"

namespace blockflow::bench {

// One network's initial weights: J (N), B (N x M, row-major), C (L x N, row-major).
struct NetworkWeights {
  std::vector<double> J, B, C;
};

// ID-1, ID-2, FB-1, FB-2, FF-1, FF-2 (SPEC §S9.4's order).
struct DirectWeights {
  std::array<NetworkWeights, 2> id, fb, ff;
};

struct Range {
  double lo, hi;
};

// The generator the engine's network blocks use (docs/neural.md): state seed ^ FNV-1a-64(stream),
// one SplitMix64 step per draw mapped to lo + (hi - lo) (z >> 11) 2^-53; J, then B, then C.
std::uint64_t fnv1a64(const std::string& text);
NetworkWeights draw_weights(std::uint64_t seed, const std::string& stream, int N, int M, int L, Range J, Range B,
                            Range C);
// Fig. 1's six networks from one seed: streams id1, id2, fb1, fb1, ff1, ff1 (FB-2 and FF-2 start
// as copies of FB-1 and FF-1, SPEC §S9.4), identifier ranges J U(0.9, 0.999), B U(-0.05, 0.05),
// C U(-0.5, 0.5); controller ranges J U(0, 0.99), B U(-0.5, 0.5), C U(-0.5, 0.5).
DirectWeights direct_weights_from_seed(std::uint64_t seed);

struct DirectSettings {
  double t_end = 500.0, Tm = 0.01;
  int nsub = 10;  // RK4 steps per Tm
  double amplitude = 10.0, frequency = 1.0;  // r = 10 sin t (SPEC §S3)
  double Ys = 12.0, Ku = 400.0, umax = 100.0;  // SPEC §S4, §S9.5
  double eta = 0.01, alpha = 0.01, eta_x = 1.0, J_max = 0.999;
  // false: eq. (13) as written and as the diagram computes it, both controller pairs evaluated
  // and weighted by the crisp rule; true: only the active pair (what a hand-written loop that
  // knows the rule is crisp may do; the same numbers, since the other pair's weight is 0).
  bool active_pair_only = false;
  MotorParams motor;
  BacklashParams gear;
  long long steps() const;  // control steps in [0, t_end)
};

// What diagrams/fig1_direct.json records at step k, in its scopes' order: tracking (r, y, u),
// identifiers (y_n, yhat, yhat1, yhat2), controllers (nfb, nff, U: the mix of eq. 13, before Ku and
// the limit), mse (the running MSE% over [0, k]).
struct DirectRow {
  double t, r, y, u, y_n, yhat, yhat1, yhat2, nfb, nff, u_mix, mse_total;
};

struct DirectMetrics {
  double mse_total = 0.0, mse_first70 = 0.0, mse_last70 = 0.0;  // SPEC §S11, percent
};

// Runs steps() steps into rows[0 .. steps()).
DirectMetrics run_direct_baseline(const DirectSettings& s, const DirectWeights& w, DirectRow* rows);

}  // namespace blockflow::bench
