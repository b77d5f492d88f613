#pragma once
// Runs a Diagram. Owns the Context, the Solver and the observers.
//
// The loop (Simulink's phase order):
//
//   initialize:
//     t = 0; x, xd = each block's initialize()
//     outputs of constant-rate blocks, once
//     major_step()
//   advance_to(t_stop):                            t_stop <= t_end
//     while t < t_stop:
//       t_next = min(next discrete hit, t_stop, t + max_step)    hits counted in integer ticks
//       integrate x from t towards t_next with the discrete outputs held
//         (the solver calls derivatives(): outputs of continuous blocks, then their xdot)
//       t = time the solver reached (exactly t_next when it lands there)
//       major_step()
//   major_step():
//     1. outputs:   every block in sorted order that is due now (continuous: always;
//                   discrete: at its hits, which lie in [0, t_end))
//     2. check:     a NaN or Inf in any output just computed stops the run (RunError)
//     3. updates:   update() of every block with discrete state that is due now
//     4. observers: every recorder that is due hands its inputs to the observers
//
// A discrete rate {period, offset} hits at the base ticks k with k*base = offset + n*period
// and k*base < t_end, so a 0.01 s block hits exactly 50 000 times in 500 s.
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "blockflow/context.h"
#include "blockflow/diagram.h"
#include "blockflow/diagram_spec.h"
#include "blockflow/observer.h"
#include "blockflow/solver.h"

namespace blockflow {

class Simulator {
 public:
  Simulator(const Diagram& diagram, SimulationSettings settings);
  ~Simulator();

  void add_observer(Observer* observer);  // not owned; must outlive the run
  void initialize();                      // idempotent; advance_to calls it
  void advance_to(double t_stop);         // throws RunError
  void run() { advance_to(settings_.t_end); }

  const Context& context() const { return context_; }
  Context& mutable_context() { return context_; }
  const Diagram& diagram() const { return diagram_; }
  const SimulationSettings& settings() const { return settings_; }
  long long steps() const { return steps_; }              // integration intervals taken
  long long major_steps() const { return major_steps_; }  // including t = 0
  // Asks the loop to stop after the current major step (safe from a signal handler).
  void request_stop() { stop_requested_.store(true, std::memory_order_relaxed); }
  bool stopped() const { return stopped_; }
  // Every block's report_metrics() on the current Context, keyed "<block id>" or
  // "<block id>.<name>", in block order.
  std::vector<std::pair<std::string, double>> metrics() const;
  // Called with the current time every 4096 major steps (for a progress display).
  void set_progress_callback(std::function<void(double)> cb) { progress_ = std::move(cb); }
  // How many times discrete rate r has hit so far.
  long long hits(int rate) const { return hits_[rate]; }

 private:
  class Derivatives;
  void major_step();
  void compute_outputs(const std::vector<int>& blocks, double t, const double* x);
  bool due(int block) const;
  long long next_event_tick(long long from_tick) const;
  void check_finite(const std::vector<int>& blocks) const;

  const Diagram& diagram_;
  SimulationSettings settings_;
  Context context_;
  std::unique_ptr<Solver> solver_;
  std::unique_ptr<Derivatives> derivatives_;
  std::vector<Observer*> observers_;
  std::function<void(double)> progress_;
  std::vector<int> continuous_blocks_;  // sorted order, continuous rate
  std::vector<int> stateful_blocks_;    // blocks with continuous state
  std::vector<int> update_blocks_;      // blocks with discrete state
  std::vector<int> due_now_;            // scratch: blocks due at this major step
  std::vector<char> rate_hit_;          // scratch: per rate, hit at this major step
  std::vector<long long> hits_;
  std::vector<double> row_;
  long long end_tick_ = 0;              // first tick at or after t_end (hits are below it)
  long long steps_ = 0, major_steps_ = 0;
  bool initialized_ = false, stopped_ = false;
  std::atomic<bool> stop_requested_{false};
};

}  // namespace blockflow
