#pragma once
// What the code of a compiled diagram (docs/compiled.md) shares with the engine: the fixed-step
// solvers' plan and step, the finiteness test, and the few values the generated function and
// the Simulator pass each other. The fixed-step solvers use the same functions, so the two
// modes do the same arithmetic in the same order.
//
// Self-contained on purpose (the standard library only): the engine embeds this file's text in
// the source it generates, so that compiling a diagram needs no header from the build tree.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace blockflow::compiled {

// n equal steps of h from t0 towards target (FixedStep's plan; simulation.md). Step k (1 .. n)
// goes from time(k - 1) to time(k): t0 + k h, except that the last ends exactly at target.
struct Plan {
  double t0 = 0.0, target = 0.0, h = 0.0, half = 0.0, sixth = 0.0;
  long long n = 0;
  double time(long long k) const { return k == n ? target : (k == 0 ? t0 : t0 + static_cast<double>(k) * h); }
};

// The smallest n with (target - t0) / n <= max_step, with a little slack so that 0.01 / 0.001 is
// 10 steps, not 11. A product with 1 / max_step instead of a quotient: it differs by an ulp at
// most, which the slack absorbs, and a division less sits on the path from one step to the next.
inline Plan make_plan(double t0, double target, double inv_max_step) {
  Plan p;
  const double n = std::ceil((target - t0) * inv_max_step - 1e-9);
  p.n = n < 1 ? 1 : static_cast<long long>(n);
  p.t0 = t0;
  p.target = target;
  p.h = (target - t0) / static_cast<double>(p.n);
  p.half = 0.5 * p.h;  // once per plan, not per step
  p.sixth = p.h / 6.0;
  return p;
}

// One classical Runge-Kutta step, x1 = x0 + h/6 (k1 + 2 k2 + 2 k3 + k4), with f(t, x, xdot) the
// derivatives. Plain loops: the state is often a handful of values, where a dynamic-size
// expression's set-up costs more than its arithmetic. kSize > 0: the size as a constant (the
// loops unroll); 0: `size`. Same operations, same order either way. stages: 5 * size values.
template <int kSize, class F>
inline void rk4_step(F&& f, double t, double h, double half, double sixth, long size_at_run_time, double* xs,
                     double* stages) {
  const long size = kSize > 0 ? kSize : size_at_run_time;
  double* const k1 = stages;
  double* const k2 = k1 + size;
  double* const k3 = k2 + size;
  double* const k4 = k3 + size;
  double* const tmp = k4 + size;
  f(t, xs, k1);
  for (long i = 0; i < size; ++i) tmp[i] = xs[i] + half * k1[i];
  f(t + half, tmp, k2);
  for (long i = 0; i < size; ++i) tmp[i] = xs[i] + half * k2[i];
  f(t + half, tmp, k3);
  for (long i = 0; i < size; ++i) tmp[i] = xs[i] + h * k3[i];
  f(t + h, tmp, k4);
  for (long i = 0; i < size; ++i) xs[i] += sixth * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}

// One forward Euler step, x1 = x0 + h f(t0, x0).
template <int kSize, class F>
inline void euler_step(F&& f, double t, double h, long size_at_run_time, double* xs, double* stages) {
  const long size = kSize > 0 ? kSize : size_at_run_time;
  f(t, xs, stages);
  for (long i = 0; i < size; ++i) xs[i] += h * stages[i];
}

// Whether v[0, n) holds a NaN or an infinity: one pass without branches, on the integer units
// (a floating-point test, v · 0 summed, measured slower: the plant's arithmetic keeps the
// floating-point units busy, the integer ones idle).
inline bool any_nonfinite(const double* v, long n) {
  constexpr std::uint64_t kExponentBits = 0x7ff0000000000000ULL;  // all ones: inf or NaN
  std::uint64_t bad = 0;
  for (long i = 0; i < n; ++i) {
    std::uint64_t bits;
    std::memcpy(&bits, v + i, sizeof bits);
    bad |= static_cast<std::uint64_t>((bits & kExponentBits) == kExponentBits);
  }
  return bad != 0;
}

// The same test over a long range (a major step's every output), two values at a time (GCC's
// vector extension: SSE2 on x86-64, whatever the flags).
inline bool any_nonfinite_wide(const double* v, long n) {
  typedef std::uint64_t Pair __attribute__((vector_size(16)));
  constexpr std::uint64_t kExponentBits = 0x7ff0000000000000ULL;
  const Pair mask = {kExponentBits, kExponentBits};
  Pair bad = {0, 0};
  long i = 0;
  for (; i + 2 <= n; i += 2) {
    Pair bits;
    std::memcpy(&bits, v + i, sizeof bits);
    bad |= (Pair)((bits & mask) == mask);
  }
  return (bad[0] | bad[1]) != 0 || (i < n && any_nonfinite(v + i, n - i));
}

// What a block's code does when it runs in the engine instead (CodeWriter::fallback): which of
// its methods, and where.
enum Call : int { kMajorOutput = 0, kStageOutput = 1, kDerivatives = 2, kUpdate = 3 };

// The generated function's view of the run, filled by the Simulator.
struct Env {
  double* signals = nullptr;  // the Context's buffers
  double* x = nullptr;
  double* xd = nullptr;
  double* work = nullptr;
  double* stages = nullptr;  // 5 values per continuous state
  double t = 0.0;            // start of the step being taken (a failure's time)
  void* simulator = nullptr;
  // Runs block b's method `call` through its Block interface (a block without compiled code,
  // or one whose code found an error: its own method then throws the message).
  void (*call)(Env* env, int call, int block, double t, const double* x, double* xdot) = nullptr;
  // Recorder r hands its values to the observers at time t.
  void (*record)(Env* env, int recorder, double t) = nullptr;
  // The Simulator's counts as the interpreted loop keeps them (Simulator::steps, major_steps),
  // carried on by the generated steps; the progress display every 4096 major steps; the stop
  // request, seen after every major step.
  long long steps = 0, major_steps = 0;
  void (*progress)(Env* env, double t) = nullptr;
  const std::atomic<bool>* stop = nullptr;
  // Set when the function returns kNonfiniteState or kNonfiniteOutput: where, and when.
  int failed_block = -1;
  double failed_t = 0.0;
};

enum Status : int { kOk = 0, kNonfiniteState = 1, kNonfiniteOutput = 2, kStopped = 3 };

// The generated entry point: steps k_begin .. k_end (1 <= k_begin <= k_end <= plan.n) of the
// plan, each followed, when below plan.n, by the major step between hits; kStopped after the
// major step at which a stop was requested. After step plan.n the Simulator takes over (the
// interval's end: a hit, a time event or t_stop).
using StepsFn = int (*)(Env* env, const Plan* plan, long long k_begin, long long k_end);
inline constexpr const char* kStepsSymbol = "blockflow_compiled_steps";
// The second: the major step at time t at which every discrete rate hits (the Simulator has
// counted the hits): every non-constant block's output, one finiteness check of them all
// (kNonfiniteOutput, failed_block -1: the Simulator names the first such block), the updates
// and the recorders.
using TickFn = int (*)(Env* env, double t);
inline constexpr const char* kTickSymbol = "blockflow_compiled_tick";

}  // namespace blockflow::compiled
