#include "blockflow/simulator.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "blockflow/errors.h"
#include "compiled_code.h"
#include "solvers/fixed_step.h"

namespace blockflow {

namespace {
constexpr std::uint64_t kExponentBits = 0x7ff0000000000000ULL;  // all ones: inf or NaN
constexpr std::uint64_t kExponentOne = 0x0010000000000000ULL;   // + 1 carries into the sign bit only then

// Whether v[begin, end) holds a NaN or an infinity (compiled_runtime.h says how).
bool any_nonfinite(const double* v, long long begin, long long end) {
  return compiled::any_nonfinite(v + begin, static_cast<long>(end - begin));  // the compiled code's test too
}

// The same over a list of [begin, end) ranges, with the other bit test: the exponent field plus
// one reaches the top bit only when the field is all ones (measured faster over the long ranges
// of a whole step, slower than the equality test in the per-block check of the plant's steps).
bool any_nonfinite(const double* v, const std::vector<std::pair<int, int>>& ranges) {
  std::uint64_t bad = 0;
  for (const auto& [begin, end] : ranges)
    for (int i = begin; i < end; ++i) {
      std::uint64_t bits;
      std::memcpy(&bits, v + i, sizeof bits);
      bad |= (bits & kExponentBits) + kExponentOne;
    }
  return (bad >> 63) != 0;
}

// [begin, end) ranges as few as they make: sorted, empty ones dropped, touching ones joined.
std::vector<std::pair<int, int>> output_ranges(const std::vector<std::pair<int, int>>& each) {
  std::vector<std::pair<int, int>> sorted;
  for (const auto& r : each)
    if (r.second > r.first) sorted.push_back(r);
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::pair<int, int>> out;
  for (const auto& r : sorted) {
    if (!out.empty() && r.first <= out.back().second) out.back().second = std::max(out.back().second, r.second);
    else out.push_back(r);
  }
  return out;
}

std::string time_text(double t) {
  std::ostringstream os;
  os.precision(12);
  os << t;
  return os.str();
}
}  // namespace

// The diagram as an ODE for the solver: outputs of the continuous blocks a stage reads, at
// (t, x), with every discrete output held, then the derivatives of the blocks with continuous
// state.
class Simulator::Derivatives final : public OdeSystem {
 public:
  explicit Derivatives(Simulator& s) : s_(s) {}
  // Called once the plan is made (the constructor's end): whether a stage is one block's
  // derivatives and nothing else, the common case of one plant fed by held discrete signals.
  void prepare() {
    single_ = s_.stage_calls_.empty() && s_.stateful_calls_.size() == 1;
    if (single_) only_ = s_.stateful_calls_.front();
  }
  // Called before each solver step. With one block's derivatives per stage, that block is the
  // one running for the whole step (the solvers' own failures are RunErrors, which name no
  // block), and the Context's buffers are read here, once, instead of at every stage.
  void begin_step() {
    if (!single_) return;
    s_.current_block_ = only_.block;
    s_.current_call_ = "derivatives";
    signals_ = s_.context_.signals.data();
    xd_ = s_.context_.xd.data();
    work_ = s_.context_.work.data();
  }
  using OdeSystem::derivatives;
  void derivatives(double t, const double* x, double* xdot) override {
    if (single_) {
      ctx_ = BlockContext(t, signals_, only_.packed, x, xd_, work_);
      only_.block->derivatives(ctx_, Vector(xdot + only_.packed[BlockLayout::kPackedX], only_.packed[BlockLayout::kPackedX + 1]));
      return;
    }
    every_block(t, x, xdot);
  }

 private:
  // The general stage, out of line so that the single block's path above stays short.
  [[gnu::noinline]] void every_block(double t, const double* xs, double* xdots) {
    Simulator& s = s_;
    s.in_stage_ = true;  // a failure names the step being integrated, not a major step's time
    if (!s.stage_calls_.empty()) s.compute_outputs(s.stage_calls_, t, xs);
    double* const signals = s.context_.signals.data();
    const double* const xd = s.context_.xd.data();
    double* const work = s.context_.work.data();
    s.current_call_ = "derivatives";
    for (const Call& c : s.stateful_calls_) {
      s.current_block_ = c.block;
      c.block->derivatives(BlockContext(t, signals, c.packed, xs, xd, work),
                           Vector(xdots + c.packed[BlockLayout::kPackedX], c.packed[BlockLayout::kPackedX + 1]));
    }
    s.current_block_ = nullptr;
    s.in_stage_ = false;
  }

  Simulator& s_;
  bool single_ = false;
  Call only_{};
  double* signals_ = nullptr;  // begin_step()'s view of the Context, for the single block's path
  const double* xd_ = nullptr;
  double* work_ = nullptr;
  // The single block's context, written here at each stage rather than made on the stack.
  BlockContext ctx_{0.0, nullptr, static_cast<const int*>(nullptr), nullptr, nullptr, nullptr};
};

Simulator::Simulator(const Diagram& diagram, SimulationSettings settings)
    : diagram_(diagram), settings_(std::move(settings)) {
  const auto settings_error = [&](std::string pointer, std::string message) {
    const int line = diagram_.line_of(pointer);
    return DiagramError(std::vector<Diagnostic>{{"sim.value", std::move(pointer), std::move(message), line}});
  };
  if (!(settings_.t_end > 0.0) || !std::isfinite(settings_.t_end))
    throw settings_error("/simulation/t_end", "t_end must be a finite number > 0");
  const bool max_step_given = settings_.max_step > 0.0;
  if (settings_.max_step <= 0.0) settings_.max_step = settings_.t_end / (settings_.solver == "dopri45" ? 50.0 : 1000.0);
  if (settings_.min_step <= 0.0) settings_.min_step = 1e-12 * std::max(1.0, settings_.t_end);
  // Step counts are 64-bit integers and step times t0 + k h must stay exact: at most 1e15
  // steps of max_step (a run of that many would take weeks anyway).
  if (!(settings_.t_end / settings_.max_step <= 1e15))
    throw settings_error("/simulation/max_step",
                       "max_step " + time_text(settings_.max_step) + " s makes t_end / max_step = " +
                           time_text(settings_.t_end / settings_.max_step) + " steps; at most 1e15");
  // The fixed-step solvers count steps with 1 / max_step: below about 5.6e-309 s (a subnormal)
  // that is infinite, and a step count from it is no number at all; 1e-300 s is the limit.
  if (!(settings_.max_step >= 1e-300) || !std::isfinite(1.0 / settings_.max_step))
    throw settings_error(max_step_given ? "/simulation/max_step" : "/simulation/t_end",
                         "max_step " + time_text(settings_.max_step) + " s" +
                             (max_step_given ? "" : " (t_end / 1000, or / 50 for dopri45)") +
                             " is too short: 1 / max_step overflows; at least 1e-300 s");
  // A fixed-step plan's steps are at least max_step / 2 unless they land on a nearby event.
  short_step_ = std::min(settings_.min_step, settings_.max_step / 4);
  solver_ = make_solver(settings_);
  solver_->resize(diagram_.continuous_state_size());
  derivatives_ = std::make_unique<Derivatives>(*this);
  const int n = diagram_.num_blocks();
  calls_.resize(n);
  for (int b = 0; b < n; ++b) {
    const BlockLayout& L = diagram_.layout(b);
    int begin = 0, end = 0;
    for (std::size_t p = 0; p < L.output_offset.size(); ++p) {
      begin = p == 0 ? L.output_offset[p] : std::min(begin, L.output_offset[p]);
      end = std::max(end, L.output_offset[p] + L.output_width[p]);
    }
    calls_[b] = {&diagram_.block(b), L.packed, begin, end};
    if (L.x_size > 0) stateful_blocks_.push_back(b);
    if (L.xd_size > 0) update_blocks_.push_back(b);
  }
  for (int b : diagram_.execution_order()) {
    order_calls_.push_back(calls_[b]);
    order_rates_.push_back(diagram_.rate_of(b));
  }
  for (int b : stateful_blocks_) stateful_calls_.push_back(calls_[b]);
  plan_skipped_work();
  {
    std::vector<std::pair<int, int>> tick;
    for (std::size_t i = 0; i < order_calls_.size(); ++i)
      if (order_rates_[i] != kRateConstant) {
        hit_calls_.push_back(order_calls_[i]);
        tick.emplace_back(order_calls_[i].outputs_begin, order_calls_[i].outputs_end);
      }
    tick_ranges_ = output_ranges(tick);
    for (int b : update_blocks_)
      if (diagram_.rate_of(b) != kRateConstant) hit_updates_.push_back(calls_[b]);
    for (std::size_t i = 0; i < diagram_.recorders().size(); ++i)
      if (diagram_.rate_of(diagram_.recorders()[i].block) != kRateConstant) hit_recorders_.push_back(static_cast<int>(i));
  }
  rate_hit_.assign(diagram_.rates().size(), 0);
  hits_.assign(diagram_.rates().size(), 0);
  // Where each recorder's values are, input by input and element by element, in one flat list.
  std::size_t widest = 0;
  record_begin_.push_back(0);
  for (const auto& r : diagram_.recorders()) {
    const BlockLayout& L = diagram_.layout(r.block);
    for (std::size_t p = 0; p < L.input_offset.size(); ++p)
      for (int e = 0; e < L.input_width[p]; ++e) record_index_.push_back(L.input_offset[p] + e);
    record_begin_.push_back(static_cast<int>(record_index_.size()));
    widest = std::max(widest, r.columns.size());  // one column per element
  }
  row_.resize(widest);
  if (diagram_.base_period() > 0.0) {
    const double ticks = std::ceil(settings_.t_end / diagram_.base_period() - 1e-9);
    if (ticks > 9e15)
      throw settings_error("/simulation/t_end", "t_end / base tick (" + time_text(diagram_.base_period()) +
                                                    " s, from " + diagram_.base_tick_source() + ") is " +
                                                    (std::isfinite(ticks) ? time_text(ticks) + " ticks" : std::string("more ticks than a double holds")) +
                                                    "; at most 9e15 (shorten t_end or use longer periods)");
    end_tick_ = static_cast<long long>(ticks);
    // With exact tick times the first tick at or after t_end is found exactly (the estimate's
    // 1e-9 of a tick is too little once a run has millions of them: a row at t_end itself, or
    // none at 0.3 when t_end is 0.30000000000000004).
    if (diagram_.exact_ticks()) {
      while (end_tick_ > 0 && diagram_.tick_time(end_tick_ - 1) >= settings_.t_end) --end_tick_;
      while (diagram_.tick_time(end_tick_) < settings_.t_end) ++end_tick_;
    }
  }
  context_ = diagram_.make_context();
  derivatives_->prepare();
  if (settings_.compiled) compile_steps();
}

// Compiled mode (docs/compiled.md): the steps between hits and the major step at which every
// rate hits as generated functions, made from the lists the interpreted loop runs.
void Simulator::compile_steps() {
  const auto* fixed = dynamic_cast<const solvers::FixedStep*>(solver_.get());
  if (!fixed) {
    const int line = diagram_.line_of("/simulation/compiled");
    throw DiagramError(std::vector<Diagnostic>{
        {"sim.value", "/simulation/compiled",
         "compiled mode runs the fixed-step solvers (rk4, euler), not " + settings_.solver +
             ": choose one of them with a max_step, or leave \"compiled\" out",
         line}});
  }
  compiled_info_.on = true;
  inv_max_step_ = fixed->inv_max_step();
  detail::StepsPlan plan;
  plan.continuous_states = diagram_.continuous_state_size();
  plan.euler = fixed->euler();
  std::unordered_map<const Block*, int> index;
  for (int b = 0; b < diagram_.num_blocks(); ++b) index[&diagram_.block(b)] = b;
  const auto code_calls = [&](const std::vector<Call>& calls) {
    std::vector<detail::CodeCall> out;
    for (const Call& c : calls) out.push_back({c.block, c.packed, index.at(c.block), c.outputs_begin, c.outputs_end});
    return out;
  };
  plan.stage_outputs = code_calls(stage_calls_);
  plan.derivatives = code_calls(stateful_calls_);
  plan.between_outputs = code_calls(between_calls_);
  plan.between_updates = code_calls(between_updates_);
  plan.between_recorders = between_recorders_;
  plan.tick_outputs = code_calls(hit_calls_);
  plan.tick_ranges = tick_ranges_;
  plan.tick_updates = code_calls(hit_updates_);
  plan.tick_recorders = hit_recorders_;
  const Block* emitting = nullptr;
  detail::GeneratedSource source;
  try {
    source = detail::generate_steps(plan, &emitting);
  } catch (const std::exception& e) {
    const std::string who = emitting ? "block '" + emitting->id() + "' (" + emitting->type() + ") failed in emit_code(): " : "";
    throw RunError("run.compile", "compiled mode: " + who + e.what() + "; nothing was run");
  }
  compiled_ = detail::CompiledCode::get(source.text);
  // The steps between hits only when there are any (a diagram of discrete blocks has none).
  if (diagram_.continuous_state_size() > 0 || diagram_.has_continuous_blocks()) compiled_fn_ = compiled_->steps();
  compiled_tick_ = compiled_->tick();
  compiled_info_.between_own = source.between_own;
  compiled_info_.between_interface = source.between_interface;
  compiled_info_.tick_own = source.tick_own;
  compiled_info_.tick_interface = source.tick_interface;
  compiled_stages_.assign(5 * static_cast<std::size_t>(plan.continuous_states), 0.0);
  env_.simulator = this;
  env_.call = &Simulator::compiled_call;
  env_.record = &Simulator::compiled_record;
  env_.progress = &Simulator::compiled_progress;
  env_.stop = &stop_requested_;
}

// A block without code of its own, or whose code found an error, called from the compiled code
// through its Block interface, as the interpreted loop calls it.
void Simulator::compiled_call(compiled::Env* env, int call, int b, double t, const double* x, double* xdot) {
  Simulator& s = *static_cast<Simulator*>(env->simulator);
  s.context_.t = env->t;  // a failure's time: the step's start at a stage, else the major step's
  const Call& c = s.calls_[b];
  double* const signals = s.context_.signals.data();
  double* const xd = s.context_.xd.data();
  double* const work = s.context_.work.data();
  const BlockContext ctx(t, signals, c.packed, x, xd, work);
  s.current_block_ = c.block;
  switch (call) {
    case compiled::kMajorOutput:
      s.current_call_ = "output";
      c.block->output(ctx);
      break;
    case compiled::kStageOutput:
      s.in_stage_ = true;
      s.current_call_ = "output";
      c.block->output(ctx);
      s.in_stage_ = false;
      break;
    case compiled::kDerivatives:
      s.current_call_ = "derivatives";
      c.block->derivatives(ctx, Vector(xdot + c.packed[BlockLayout::kPackedX], c.packed[BlockLayout::kPackedX + 1]));
      break;
    default:
      s.current_call_ = "update";
      c.block->update(ctx, Vector(xd + c.packed[BlockLayout::kPackedXd], c.packed[BlockLayout::kPackedXd + 1]));
      break;
  }
  s.current_block_ = nullptr;
}

// A recorder between hits: the observers see the Simulator as the interpreted loop has it then.
void Simulator::compiled_record(compiled::Env* env, int recorder, double t) {
  Simulator& s = *static_cast<Simulator*>(env->simulator);
  s.context_.t = t;
  s.steps_ = env->steps;
  s.major_steps_ = env->major_steps;
  s.record(recorder);
}

void Simulator::compiled_progress(compiled::Env* env, double t) {
  Simulator& s = *static_cast<Simulator*>(env->simulator);
  s.steps_ = env->steps;
  s.major_steps_ = env->major_steps;
  if (s.progress_ && (s.major_steps_ >> 12) != s.progress_mark_) {
    s.progress_mark_ = s.major_steps_ >> 12;
    s.progress_(t);
  }
}

// Steps 1 .. n of the plan to target.t taken by the compiled code, with the major steps
// between them; the last major step (at target.t) is left to advance. Those major steps need
// none of major_step()'s rate bookkeeping: no rate hits inside the interval (its end is the next
// hit), and major_step() recounts the hits at the interval's end. The generated code keeps the
// step counts, shows the progress and sees a stop request as the interpreted loop does. NotTaken
// when the plan is one step: the solver takes it.
Simulator::CompiledSteps Simulator::compiled_steps(const Target& target) {
  const compiled::Plan plan = compiled::make_plan(context_.t, target.t, inv_max_step_);
  if (plan.n < 2) return CompiledSteps::NotTaken;
  env_.signals = context_.signals.data();
  env_.x = context_.x.data();
  env_.xd = context_.xd.data();
  env_.work = context_.work.data();
  env_.stages = compiled_stages_.data();
  env_.steps = steps_;
  env_.major_steps = major_steps_;
  context_.at_tick = false;  // as at every major step between hits
  int status = compiled::kOk;
  try {
    status = compiled_fn_(&env_, &plan, 1, plan.n);
  } catch (...) {
    steps_ = env_.steps;  // the steps before the failing call
    major_steps_ = env_.major_steps;
    throw;
  }
  steps_ = env_.steps;
  major_steps_ = env_.major_steps;
  short_steps_ = 0;  // each step of a plan of two or more is at least max_step / 2 long
  switch (status) {
    case compiled::kOk:
      context_.t = plan.time(plan.n - 1);
      return CompiledSteps::Taken;
    case compiled::kStopped:
      context_.t = env_.t;  // the major step after which the stop was seen
      stopped_ = true;
      return CompiledSteps::Stopped;
    default:
      context_.t = env_.failed_t;
      if (status == compiled::kNonfiniteState) report_nonfinite_state();
      report_nonfinite(calls_[env_.failed_block]);
      throw RunError("run.failed", "compiled code returned status " + std::to_string(status));  // not reached
  }
}

Simulator::~Simulator() = default;

// An observer added after the run began starts then: on_start now, the rows from the next
// recorded step on (a recorder that never had on_start would index tables it never made).
void Simulator::add_observer(Observer* observer) {
  observers_.push_back(observer);
  if (initialized_) observer->on_start(diagram_);
}

// Which blocks a solver stage and a major step between hits must compute (simulator.h). Both
// walk the connections backwards from the blocks whose inputs are read then.
void Simulator::plan_skipped_work() {
  const int n = diagram_.num_blocks();
  std::vector<std::vector<int>> drivers(n);
  for (const Connection& c : diagram_.connections()) drivers[c.to_block].push_back(c.from_block);
  auto mark_upstream = [&](std::vector<char>& marked, std::vector<int> todo, auto recomputed) {
    while (!todo.empty()) {
      const int b = todo.back();
      todo.pop_back();
      for (int d : drivers[b])
        if (!marked[d] && recomputed(d)) {
          marked[d] = 1;
          todo.push_back(d);
        }
    }
  };
  const auto continuous = [&](int b) { return diagram_.rate_of(b) == kRateContinuous; };
  const auto every_major_step = [&](int b) {
    return diagram_.rate_of(b) == kRateContinuous || diagram_.rate_of(b) == kRateFixedInMinorStep;
  };

  // A stage reads the inputs of every block with continuous state; a stateful block that has
  // a work area computes its own output too, since its derivatives may read what output() left.
  std::vector<char> stage(n, 0);
  for (int b : stateful_blocks_)
    if (diagram_.layout(b).work_size > 0 && continuous(b)) stage[b] = 1;
  mark_upstream(stage, stateful_blocks_, continuous);

  // Between hits, the blocks due are the continuous and fixed-in-minor-step ones. Needed: the
  // updated (discrete state), recorded, output-less and work-area blocks, the fixed-in-minor-step
  // blocks whose held value a stage reads, and what feeds them.
  std::vector<char> live(n, 0);
  for (int b = 0; b < n; ++b) {
    if (!every_major_step(b)) continue;
    const BlockLayout& L = diagram_.layout(b);
    if (L.xd_size > 0 || L.work_size > 0 || diagram_.block(b).num_outputs() == 0) live[b] = 1;
  }
  for (const Recorder& r : diagram_.recorders())
    if (every_major_step(r.block)) live[r.block] = 1;
  for (int b = 0; b < n; ++b)
    if (stage[b] || diagram_.layout(b).x_size > 0)
      for (int d : drivers[b])
        if (diagram_.rate_of(d) == kRateFixedInMinorStep) live[d] = 1;
  std::vector<int> roots;
  for (int b = 0; b < n; ++b)
    if (live[b]) roots.push_back(b);
  mark_upstream(live, roots, every_major_step);

  for (int b : diagram_.execution_order()) {
    if (stage[b] && continuous(b)) stage_calls_.push_back(calls_[b]);
    if (live[b]) between_calls_.push_back(calls_[b]);
  }
  for (int b : update_blocks_)
    if (every_major_step(b)) between_updates_.push_back(calls_[b]);
  for (std::size_t i = 0; i < diagram_.recorders().size(); ++i)
    if (every_major_step(diagram_.recorders()[i].block)) between_recorders_.push_back(static_cast<int>(i));
}

void Simulator::compute_outputs(const std::vector<Call>& calls, double t, const double* x) {
  double* signals = context_.signals.data();
  const double* xd = context_.xd.data();
  double* work = context_.work.data();
  current_call_ = "output";
  for (const Call& c : calls) {
    current_block_ = c.block;
    c.block->output(BlockContext(t, signals, c.packed, x, xd, work));
  }
}

bool Simulator::due(int b) const {
  const int r = diagram_.rate_of(b);
  if (r >= 0) return rate_hit_[r] != 0;
  return r != kRateConstant;  // continuous and fixed-in-minor-step: every major step
}

// The outputs are checked right after they are computed; the message is made only when one is
// not finite.
void Simulator::output_checked(const Call& c) {
  double* signals = context_.signals.data();
  current_block_ = c.block;
  current_call_ = "output";
  c.block->output(BlockContext(context_.t, signals, c.packed, context_.x.data(), context_.xd.data(), context_.work.data()));
  if (any_nonfinite(signals, c.outputs_begin, c.outputs_end)) report_nonfinite(c);
}

// The first of calls[0, count) (in sorted order, so upstream of what its value reached) with a
// NaN or infinity among its outputs is named; nothing happens when there is none.
void Simulator::report_first_nonfinite(const Call* calls, std::size_t count) const {
  const double* signals = context_.signals.data();
  for (std::size_t i = 0; i < count; ++i)
    if (any_nonfinite(signals, calls[i].outputs_begin, calls[i].outputs_end)) report_nonfinite(calls[i]);
}

void Simulator::report_nonfinite(const Call& c) const {
  const double* s = context_.signals.data();
  const int* port = c.packed + BlockLayout::kPackedPorts + 2 * c.packed[BlockLayout::kPackedInputs];
  for (int p = 0, n = c.packed[BlockLayout::kPackedOutputs]; p < n; ++p, port += 2)
    for (int e = 0; e < port[1]; ++e) {
      const double v = s[port[0] + e];
      if (std::isfinite(v)) continue;
      const Block& blk = *c.block;
      std::string name = blk.output_port(p).name;
      if (port[1] > 1) name += "[" + std::to_string(e) + "]";
      throw RunError("run.nonfinite", "block '" + blk.id() + "' (" + blk.type() + ") output " + name + " is " +
                                          (std::isnan(v) ? "NaN" : "infinite") + " at t = " + time_text(context_.t) +
                                          " s; the run stops here (outputs up to the previous step are kept)");
    }
}

void Simulator::record(int i) {
  const double* const signals = context_.signals.data();
  const int* const index = record_index_.data() + record_begin_[i];
  const std::size_t n = static_cast<std::size_t>(record_begin_[i + 1] - record_begin_[i]);
  double* const row = row_.data();
  for (std::size_t k = 0; k < n; ++k) row[k] = signals[index[k]];
  const std::span<const double> values(row, n);
  for (Observer* o : observers_) o->on_record(i, context_.t, values);
}

long long Simulator::next_event_tick(long long from) const {
  long long best = std::numeric_limits<long long>::max();
  for (const Rate& r : diagram_.rates()) {
    long long k;
    if (from < r.offset_ticks) k = r.offset_ticks;
    else k = r.offset_ticks + ((from - r.offset_ticks) / r.period_ticks + 1) * r.period_ticks;
    best = std::min(best, k);
  }
  return best;
}

void Simulator::initialize() {
  if (initialized_) return;
  initialized_ = true;
  try {
    for (Observer* o : observers_) o->on_start(diagram_);
    // Constant blocks, once, in sorted order.
    for (std::size_t i = 0; i < order_calls_.size(); ++i)
      if (order_rates_[i] == kRateConstant) output_checked(order_calls_[i]);
    major_step();
  } catch (...) {
    rethrow_as_run_error();
  }
}

void Simulator::major_step() {
  const bool tick_here = context_.at_tick && diagram_.base_period() > 0.0 && context_.tick < end_tick_;
  bool every_rate_hit = false;  // every rate hits at this step: every non-constant block is due
  if (tick_here || any_rate_hit_) {
    const auto& rates = diagram_.rates();
    any_rate_hit_ = false;
    every_rate_hit = true;
    for (std::size_t r = 0; r < rates.size(); ++r) {
      const long long k = context_.tick - rates[r].offset_ticks;
      rate_hit_[r] = tick_here && k >= 0 && k % rates[r].period_ticks == 0;
      hits_[r] += rate_hit_[r];
      any_rate_hit_ = any_rate_hit_ || rate_hit_[r];
      every_rate_hit = every_rate_hit && rate_hit_[r];
    }
  }
  // The Context's buffers do not move during a step: read them once, not after every call.
  const double t = context_.t;
  double* const signals = context_.signals.data();
  const double* const x = context_.x.data();
  double* const xd = context_.xd.data();
  double* const work = context_.work.data();
  const auto output = [&](const Call& c) {  // 1. output
    current_block_ = c.block;
    c.block->output(BlockContext(t, signals, c.packed, x, xd, work));
  };
  const auto output_checked = [&](const Call& c) {  // 1. and 2. no NaN or Inf goes further
    output(c);
    if (any_nonfinite(signals, c.outputs_begin, c.outputs_end)) report_nonfinite(c);
  };
  const auto update = [&](const Call& c) {  // 3. discrete update
    const int* at = c.packed + BlockLayout::kPackedXd;  // offset, size
    current_block_ = c.block;
    c.block->update(BlockContext(t, signals, c.packed, x, xd, work), Vector(xd + at[0], at[1]));
  };
  current_call_ = "output";
  if (!any_rate_hit_) {
    // Between hits (the solver's steps between control ticks): the precomputed lists, a few
    // blocks (the plant's), each checked as it is computed.
    for (const Call& c : between_calls_) output_checked(c);
    current_call_ = "update";
    for (const Call& c : between_updates_) update(c);
    current_block_ = nullptr;
    for (int i : between_recorders_) record(i);  // 4. observers
  } else {
    if (every_rate_hit && compiled_tick_) {
      // Compiled mode: the same step, outputs, check, updates and recorders, as generated code.
      env_.signals = signals;
      env_.x = context_.x.data();
      env_.xd = xd;
      env_.work = work;
      env_.t = t;  // a failure's time (Simulator::compiled_call)
      env_.steps = steps_;  // what a recorder's observers read (Simulator::compiled_record)
      env_.major_steps = major_steps_;
      int status = compiled::kOk;
      try {
        status = compiled_tick_(&env_, t);
      } catch (...) {
        // As below: a block upset by a NaN or infinity computed before it, the value's block.
        std::size_t i = 0;
        while (i < hit_calls_.size() && hit_calls_[i].block != current_block_) ++i;
        report_first_nonfinite(hit_calls_.data(), i);
        throw;
      }
      current_block_ = nullptr;
      if (status != compiled::kOk) report_first_nonfinite(hit_calls_.data(), hit_calls_.size());
      ++major_steps_;
      return;
    }
    if (every_rate_hit) {
      // Every block but the constants is due (a single-rate diagram's every tick): the list
      // made for it, with no test per block. A long one is read ahead of the calls (its blocks
      // no longer in the cache); a short one is, and the prefetches would only cost.
      const Call* const calls = hit_calls_.data();
      const std::size_t n = hit_calls_.size();
      std::size_t i = 0;
      try {
        if (n > 64) {
          for (; i < n; ++i) {
            if (i + 16 < n) __builtin_prefetch(calls[i + 16].block);
            output(calls[i]);
          }
        } else {
          for (; i < n; ++i) output(calls[i]);
        }
      } catch (...) {
        // A block upset by a NaN or infinity computed before it at this step: the value's block.
        report_first_nonfinite(calls, i);
        throw;
      }
      // 2. No NaN or Inf goes further: one pass over the outputs of the step, all of them
      // computed now (the ranges of exactly these calls), instead of one check per call.
      if (any_nonfinite(signals, tick_ranges_)) report_first_nonfinite(calls, n);
    } else {
      const std::size_t n = order_calls_.size();
      for (std::size_t i = 0; i < n; ++i) {  // in sorted order
        if (i + 16 < n) __builtin_prefetch(order_calls_[i + 16].block);
        const int r = order_rates_[i];
        // Each due block checked as it is computed: the others hold their outputs.
        if (r >= 0 ? rate_hit_[r] != 0 : r != kRateConstant) output_checked(order_calls_[i]);
      }
    }
    current_call_ = "update";
    if (every_rate_hit) {
      for (const Call& c : hit_updates_) update(c);
      current_block_ = nullptr;
      for (int i : hit_recorders_) record(i);
    } else {
      for (int b : update_blocks_)
        if (due(b)) update(calls_[b]);
      current_block_ = nullptr;
      const auto& recs = diagram_.recorders();
      for (std::size_t i = 0; i < recs.size(); ++i)
        if (due(recs[i].block)) record(static_cast<int>(i));
    }
  }
  ++major_steps_;
}

std::vector<std::pair<std::string, double>> Simulator::metrics(std::optional<RunError>* failure) const {
  std::vector<std::pair<std::string, double>> out;
  std::vector<Block::Metric> m;
  for (int b = 0; b < diagram_.num_blocks(); ++b) {
    m.clear();
    const BlockLayout& L = diagram_.layout(b);
    const Block& blk = diagram_.block(b);
    try {
      // report_metrics only reads; BlockContext carries a writable signal pointer for output().
      blk.report_metrics(BlockContext(context_.t, const_cast<double*>(context_.signals.data()), L, context_.x.data(),
                                      context_.xd.data(), const_cast<double*>(context_.work.data())),
                         m);
    } catch (...) {
      // After the run, not during it: the rows and the other blocks' metrics stand.
      std::string why = "it threw an exception that is not a std::exception";
      try {
        throw;
      } catch (const std::exception& e) {
        why = e.what();
      } catch (...) {
      }
      RunError e("run.metrics", "block '" + blk.id() + "' (" + blk.type() + ") failed in report_metrics() at t = " +
                                    time_text(context_.t) + " s: " + why + "; its metrics are not reported");
      if (!failure) throw e;
      if (!failure->has_value()) failure->emplace(e);  // the first one
      continue;
    }
    for (const auto& x : m) out.emplace_back(x.name.empty() ? blk.id() : blk.id() + "." + x.name, x.value);
  }
  return out;
}

void Simulator::rethrow_as_run_error() const {
  const Block* const b = current_block_;
  current_block_ = nullptr;
  // During a solver step a block runs at stage times after t: name the step.
  const std::string at = in_stage_ || std::string(current_call_) == "derivatives"
                             ? " while integrating from t = " + time_text(context_.t) + " s"
                             : " at t = " + time_text(context_.t) + " s";
  in_stage_ = false;
  const std::string who = b ? "block '" + b->id() + "' (" + b->type() + ") failed in " + current_call_ + "()" + at + ": " : "";
  const std::string stop = "; the run stops here (outputs up to the previous step are kept)";
  try {
    throw;
  } catch (const RunError&) {
    throw;
  } catch (const std::exception& e) {
    if (!b) throw RunError("run.failed", std::string("the run failed") + at + ": " + e.what());
    throw RunError("run.block", who + e.what() + stop);
  } catch (...) {
    if (!b) throw RunError("run.failed", "the run failed" + at + ": an exception that is not a std::exception");
    throw RunError("run.block", who + "it threw an exception that is not a std::exception" + stop);
  }
}

void Simulator::advance_to(double t_stop) {
  try {
    advance(t_stop);
  } catch (...) {
    rethrow_as_run_error();
  }
}

// The end of the next interval from context_.t: the next discrete hit, the earliest time event
// of a block, or t_stop, whichever comes first.
Simulator::Target Simulator::choose_target(double t_stop) {
  Target target{t_stop};
  if (diagram_.base_period() > 0.0) {
    if (next_tick_from_ != context_.tick) {
      next_tick_ = next_event_tick(context_.tick);
      next_tick_time_ = diagram_.tick_time(next_tick_);
      next_tick_from_ = context_.tick;
    }
    const long long k = next_tick_;
    if (k < end_tick_) {
      const double tk = next_tick_time_;
      if (tk <= target.t) target = {tk, true, k};
    }
  }
  if (diagram_.time_event_blocks().empty()) return target;
  current_call_ = "next_time_event";
  for (int b : diagram_.time_event_blocks()) {
    current_block_ = &diagram_.block(b);
    const double te = diagram_.block(b).next_time_event(context_.t);
    // NaN is a bug in the block (it would be skipped silently); a time not after t means none.
    if (std::isnan(te)) throw std::runtime_error("it returned NaN (return +infinity when there is no next event)");
    if (!(te > context_.t)) continue;
    const double slack = 1e-12 * std::max(1.0, std::fabs(te));
    if (te < target.t - slack) target = {te, false, 0, &diagram_.block(b)};
  }
  current_block_ = nullptr;
  return target;
}

void Simulator::advance(double t_stop) {
  initialize();
  t_stop = std::min(t_stop, settings_.t_end);
  const bool integrate = diagram_.continuous_state_size() > 0 || diagram_.has_continuous_blocks();
  // The interval's end: the next discrete hit, a block's time event, or t_stop. Chosen when
  // the last one is reached (or at the start of this call), then kept while the solver's steps
  // stop short of it: nothing can come before it in between (a hit is counted in ticks, and a
  // block's next time event after any t inside the interval is the one it gave at its start).
  Target target{t_stop};
  bool short_of_target = false;  // the last step ended before target: aim at it again
  while (context_.t < t_stop) {
    if (stop_requested_.load(std::memory_order_relaxed)) {
      stopped_ = true;
      return;
    }
    if (!short_of_target) target = choose_target(t_stop);
    double reached = target.t;
    if (integrate) {
      const CompiledSteps compiled = compiled_fn_ ? compiled_steps(target) : CompiledSteps::NotTaken;
      if (compiled == CompiledSteps::Stopped) return;
      if (compiled == CompiledSteps::NotTaken) {
        derivatives_->begin_step();
        reached = solver_->step(*derivatives_, context_.t, target.t, context_.x);
      }
    }
    current_block_ = nullptr;
    ++steps_;
    // A run whose time events keep its major steps shorter than min_step does not advance: a
    // block whose events creep (t plus an ulp, plus 1e-13 s) would make it crawl for ever. A few
    // such steps happen (an event a rounding away from a hit); thousands in a row do not. (Steps
    // to an advance_to's own t_stop are the caller's choice and not counted.)
    if (target.event_block && reached - context_.t < short_step_) {
      if (++short_steps_ > 1000)
        throw RunError("run.stalled", "the run stalls at t = " + time_text(context_.t) +
                                          " s: 1000 major steps in a row to time events were each shorter than " +
                                          time_text(short_step_) + " s (min_step, or a quarter of max_step when less); block '" +
                                          target.event_block->id() + "' (" + target.event_block->type() +
                                          ")'s next_time_event() set the last of them; the run stops here (outputs up to "
                                          "the previous step are kept)");
    } else {
      short_steps_ = 0;
    }
    short_of_target = reached < target.t;
    if (!short_of_target) {
      context_.t = target.t;
      if (target.is_tick) {
        context_.tick = target.tick;
        context_.at_tick = true;
      } else {
        context_.at_tick = false;
      }
    } else {
      context_.t = reached;
      context_.at_tick = false;
    }
    if (any_nonfinite(context_.x.data(), 0, context_.x.size())) report_nonfinite_state();
    major_step();
    if (progress_ && (major_steps_ >> 12) != progress_mark_) {  // every 4096 major steps
      progress_mark_ = major_steps_ >> 12;
      progress_(context_.t);
    }
  }
}

void Simulator::report_nonfinite_state() const {
  for (Eigen::Index i = 0; i < context_.x.size(); ++i) {
    if (std::isfinite(context_.x[i])) continue;
    std::string owner = "?";
    for (int b : stateful_blocks_) {
      const BlockLayout& L = diagram_.layout(b);
      if (i >= L.x_offset && i < L.x_offset + L.x_size)
        owner = "block '" + diagram_.block(b).id() + "' (" + diagram_.block(b).type() + ") state " +
                std::to_string(i - L.x_offset);
    }
    throw RunError("run.nonfinite", owner + " became " + (std::isnan(context_.x[i]) ? "NaN" : "infinite") +
                                        " while integrating to t = " + time_text(context_.t) + " s");
  }
  throw RunError("run.failed", "no state is NaN or infinite");  // not reached: called when one is
}

}  // namespace blockflow
