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
//       t_next = min(next discrete hit, next time event, t_stop)  hits counted in integer ticks
//         (the solver takes steps of at most max_step to it; t_next, and so each block's
//         next_time_event, is asked again only once it is reached)
//       integrate x from t towards t_next with the discrete outputs held
//         (the solver calls derivatives(): outputs of continuous blocks, then their xdot)
//       t = time the solver reached (exactly t_next when it lands there)
//       major_step()
//   major_step():
//     1. outputs:   every block in sorted order that is due now (continuous: always;
//                   discrete: at its hits, which lie in [0, t_end)); at a major step where no
//                   discrete rate hits, only those whose outputs something due reads (below)
//     2. check:     a NaN or Inf in any output just computed stops the run (RunError)
//     3. updates:   update() of every block with discrete state that is due now
//     4. observers: every recorder that is due hands its inputs to the observers
//
// A discrete rate {period, offset} hits at the base ticks k with k*base = offset + n*period
// and k*base < t_end, so a 0.01 s block hits exactly 50 000 times in 500 s.
//
// Compiled mode (settings.compiled, docs/compiled.md) runs the same lists of calls -- a fixed-step
// solver's steps between hits with their major steps, and a major step at which every rate hits --
// as generated code, with the same results to the bit.
//
// Work that no one reads is skipped; the results are the same to the bit:
//   - a solver stage computes only the continuous blocks that feed, directly or through other
//     continuous blocks, a block with continuous state (the rest is not read during stages);
//   - a major step at which no discrete rate hits (the solver steps between control ticks)
//     computes only the blocks due now that are needed by a block updated now, a recorder, a
//     block with no outputs or with a work area, or the next solver stages, and the blocks that
//     feed those. A continuous sine feeding only a zero-order hold is then computed at the
//     hold's hits alone; its signal holds that value in between, as a discrete one would.
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "blockflow/compiled_runtime.h"
#include "blockflow/context.h"
#include "blockflow/diagram.h"
#include "blockflow/diagram_spec.h"
#include "blockflow/observer.h"
#include "blockflow/solver.h"

namespace blockflow {
namespace detail {
class CompiledCode;  // engine/src/compiled_code.h
}  // namespace detail

class Simulator {
 public:
  Simulator(const Diagram& diagram, SimulationSettings settings);
  ~Simulator();

  // Not owned; must outlive the run. One added after the run began (after initialize() or an
  // advance_to) gets on_start then and the rows of the steps after it.
  void add_observer(Observer* observer);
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
  // With `failure`: a block whose report_metrics() throws is left out, the others' metrics are
  // returned, and *failure holds the first such error (run.metrics); without it, that throws.
  std::vector<std::pair<std::string, double>> metrics(std::optional<RunError>* failure = nullptr) const;
  // Called with the current time every 4096 major steps (for a progress display).
  void set_progress_callback(std::function<void(double)> cb) { progress_ = std::move(cb); }
  // How many times discrete rate r has hit so far.
  long long hits(int rate) const { return hits_[rate]; }
  // Compiled mode (settings.compiled, docs/compiled.md): whether the steps between hits and the
  // major steps at which every rate hits run as compiled code, and of their block calls how
  // many are the blocks' own code and how many go through the Block interface.
  struct CompiledInfo {
    bool on = false;
    int between_own = 0, between_interface = 0;  // the steps between hits: stages and major steps
    int tick_own = 0, tick_interface = 0;        // the major step at which every rate hits
  };
  const CompiledInfo& compiled_info() const { return compiled_info_; }

 private:
  class Derivatives;
  // One block's run-time call: what the loops need of it, in one place.
  struct Call {
    const Block* block;
    const int* packed;               // its BlockLayout::packed
    int outputs_begin, outputs_end;  // its outputs in the signal buffer (the builder lays them out contiguously)
  };
  void major_step();
  void advance(double t_stop);  // advance_to's loop
  enum class CompiledSteps { NotTaken, Taken, Stopped };
  struct Target;
  CompiledSteps compiled_steps(const Target& target);  // steps 1 .. n to target in compiled code
  void compile_steps();                                // the constructor's, when settings.compiled
  static void compiled_call(compiled::Env* env, int call, int block, double t, const double* x, double* xdot);
  static void compiled_record(compiled::Env* env, int recorder, double t);
  static void compiled_progress(compiled::Env* env, double t);
  [[noreturn]] void report_nonfinite_state() const;    // the state holds a NaN or infinity
  // The end of an interval: a discrete hit (tick), a block's time event, or t_stop.
  struct Target {
    double t;
    bool is_tick = false;
    long long tick = 0;
    const Block* event_block = nullptr;  // whose time event it is, if it is one
  };
  Target choose_target(double t_stop);
  void compute_outputs(const std::vector<Call>& calls, double t, const double* x);
  void output_checked(const Call& c);  // output() at the current time, then the finiteness check
  void record(int recorder);
  bool due(int block) const;
  long long next_event_tick(long long from_tick) const;
  void report_nonfinite(const Call& c) const;  // throws when one of c's outputs is NaN or infinite
  void report_first_nonfinite(const Call* calls, std::size_t count) const;  // report_nonfinite of each, in order
  void plan_skipped_work();
  // Inside a catch: a RunError goes on as it is; anything else a block's code threw becomes
  // RunError run.block naming the block, the call and the time (run.failed when no block's
  // code was running).
  [[noreturn]] void rethrow_as_run_error() const;

  const Diagram& diagram_;
  SimulationSettings settings_;
  Context context_;
  std::unique_ptr<Solver> solver_;
  std::unique_ptr<Derivatives> derivatives_;
  std::vector<Observer*> observers_;
  std::function<void(double)> progress_;
  std::vector<Call> calls_;             // per block
  std::vector<Call> order_calls_;       // sorted order
  std::vector<int> order_rates_;        // rate of order_calls_[i]
  std::vector<int> stateful_blocks_;    // blocks with continuous state
  std::vector<Call> stateful_calls_;    // their calls
  std::vector<int> update_blocks_;      // blocks with discrete state
  std::vector<Call> stage_calls_;       // sorted order: the continuous blocks a solver stage needs
  std::vector<Call> between_calls_;     // sorted order: computed at a major step with no rate hit
  std::vector<Call> between_updates_;   // updated at a major step with no rate hit
  std::vector<int> between_recorders_;  // recorders due at a major step with no rate hit
  // The signal ranges checked for NaN and infinity after the outputs of a major step at which
  // every rate hits: the outputs of hit_calls_, sorted, touching ranges joined.
  std::vector<std::pair<int, int>> tick_ranges_;
  std::vector<char> rate_hit_;          // scratch: per rate, hit at this major step
  bool any_rate_hit_ = false;           // some rate_hit_ is set
  std::vector<Call> hit_calls_;         // sorted order: the non-constant blocks (due when every rate hits)
  std::vector<Call> hit_updates_;       // the non-constant blocks with discrete state
  std::vector<int> hit_recorders_;      // the non-constant recorders
  std::vector<long long> hits_;
  std::vector<double> row_;             // scratch: one recorder's values
  std::vector<int> record_index_;       // the signals each recorder records, recorder after recorder
  std::vector<int> record_begin_;       // recorder i's are record_index_[record_begin_[i], record_begin_[i + 1])
  long long end_tick_ = 0;              // first tick at or after t_end (hits are below it)
  long long next_tick_ = 0, next_tick_from_ = -1;  // next_event_tick(next_tick_from_), cached
  double next_tick_time_ = 0.0;                     // its time, diagram_.tick_time(next_tick_)
  long long steps_ = 0, major_steps_ = 0;
  long long short_steps_ = 0;  // consecutive major steps shorter than short_step_ (a stalled run)
  double short_step_ = 0.0;    // min(min_step, max_step / 4)
  bool initialized_ = false, stopped_ = false;
  // The block whose code runs now and which of its calls (for rethrow_as_run_error); null
  // while the engine's own code runs.
  mutable const Block* current_block_ = nullptr;
  mutable const char* current_call_ = "";
  mutable bool in_stage_ = false;  // current_block_ runs in a solver stage (during a step from context_.t)
  std::atomic<bool> stop_requested_{false};
  long long progress_mark_ = 0;  // major_steps_ / 4096 when progress_ was last called
  // Compiled mode: the loaded code, the Env it is called with, its stages' buffer.
  std::shared_ptr<const detail::CompiledCode> compiled_;
  compiled::StepsFn compiled_fn_ = nullptr;
  compiled::TickFn compiled_tick_ = nullptr;
  compiled::Env env_;
  std::vector<double> compiled_stages_;
  double inv_max_step_ = 0.0;
  CompiledInfo compiled_info_;
};

}  // namespace blockflow
