#include "blockflow/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "blockflow/errors.h"

namespace blockflow {

namespace {
std::string time_text(double t) {
  std::ostringstream os;
  os.precision(12);
  os << t;
  return os.str();
}
}  // namespace

// The diagram as an ODE for the solver: outputs of the continuous blocks at (t, x), with every
// discrete output held, then the derivatives of the blocks with continuous state.
class Simulator::Derivatives : public OdeSystem {
 public:
  explicit Derivatives(Simulator& s) : s_(s) {}
  void derivatives(double t, const Eigen::VectorXd& x, Eigen::VectorXd& xdot) override {
    s_.compute_outputs(s_.continuous_blocks_, t, x.data());
    const Diagram& d = s_.diagram_;
    double* signals = s_.context_.signals.data();
    const double* xd = s_.context_.xd.data();
    double* work = s_.context_.work.data();
    for (int b : s_.stateful_blocks_) {
      const BlockLayout& L = d.layout(b);
      d.block(b).derivatives(BlockContext(t, signals, L, x.data(), xd, work), Vector(xdot.data() + L.x_offset, L.x_size));
    }
  }

 private:
  Simulator& s_;
};

Simulator::Simulator(const Diagram& diagram, SimulationSettings settings)
    : diagram_(diagram), settings_(std::move(settings)) {
  if (!(settings_.t_end > 0.0) || !std::isfinite(settings_.t_end))
    throw DiagramError("sim.value", "/simulation/t_end", "t_end must be a finite number > 0");
  if (settings_.max_step <= 0.0) settings_.max_step = settings_.t_end / (settings_.solver == "dopri45" ? 50.0 : 1000.0);
  if (settings_.min_step <= 0.0) settings_.min_step = 1e-12 * std::max(1.0, settings_.t_end);
  solver_ = make_solver(settings_);
  solver_->resize(diagram_.continuous_state_size());
  derivatives_ = std::make_unique<Derivatives>(*this);
  for (int b : diagram_.execution_order())
    if (diagram_.rate_of(b) == kRateContinuous) continuous_blocks_.push_back(b);
  for (int b = 0; b < diagram_.num_blocks(); ++b) {
    if (diagram_.layout(b).x_size > 0) stateful_blocks_.push_back(b);
    if (diagram_.layout(b).xd_size > 0) update_blocks_.push_back(b);
  }
  due_now_.reserve(diagram_.num_blocks());
  rate_hit_.assign(diagram_.rates().size(), 0);
  hits_.assign(diagram_.rates().size(), 0);
  std::size_t widest = 0;
  for (const auto& r : diagram_.recorders()) widest = std::max(widest, r.columns.size());
  row_.resize(widest);
  if (diagram_.base_period() > 0.0) {
    const double n = std::ceil(settings_.t_end / diagram_.base_period() - 1e-9);
    if (n > 9e15)
      throw DiagramError("sim.value", "/simulation/t_end",
                         "t_end / base tick is too many ticks (" + time_text(n) + "); shorten t_end or use longer periods");
    end_tick_ = static_cast<long long>(n);
  }
  context_ = diagram_.make_context();
}

Simulator::~Simulator() = default;

void Simulator::add_observer(Observer* observer) { observers_.push_back(observer); }

void Simulator::compute_outputs(const std::vector<int>& blocks, double t, const double* x) {
  double* signals = context_.signals.data();
  const double* xd = context_.xd.data();
  double* work = context_.work.data();
  for (int b : blocks) diagram_.block(b).output(BlockContext(t, signals, diagram_.layout(b), x, xd, work));
}

bool Simulator::due(int b) const {
  const int r = diagram_.rate_of(b);
  if (r >= 0) return rate_hit_[r] != 0;
  return r != kRateConstant;  // continuous and fixed-in-minor-step: every major step
}

void Simulator::check_finite(const std::vector<int>& blocks) const {
  const double* s = context_.signals.data();
  for (int b : blocks) {
    const BlockLayout& L = diagram_.layout(b);
    for (std::size_t p = 0; p < L.output_offset.size(); ++p)
      for (int e = 0; e < L.output_width[p]; ++e) {
        const double v = s[L.output_offset[p] + e];
        if (std::isfinite(v)) continue;
        const Block& blk = diagram_.block(b);
        std::string port = blk.output_port(static_cast<int>(p)).name;
        if (L.output_width[p] > 1) port += "[" + std::to_string(e) + "]";
        throw RunError("run.nonfinite", "block '" + blk.id() + "' (" + blk.type() + ") output " + port + " is " +
                                            (std::isnan(v) ? "NaN" : "infinite") + " at t = " + time_text(context_.t) +
                                            " s; the run stops here (outputs up to the previous step are kept)");
      }
  }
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
  for (Observer* o : observers_) o->on_start(diagram_);
  // Constant blocks, once, in sorted order.
  due_now_.clear();
  for (int b : diagram_.execution_order())
    if (diagram_.rate_of(b) == kRateConstant) due_now_.push_back(b);
  compute_outputs(due_now_, context_.t, context_.x.data());
  check_finite(due_now_);
  major_step();
}

void Simulator::major_step() {
  const bool tick_here = context_.at_tick && diagram_.base_period() > 0.0 && context_.tick < end_tick_;
  const auto& rates = diagram_.rates();
  for (std::size_t r = 0; r < rates.size(); ++r) {
    const long long k = context_.tick - rates[r].offset_ticks;
    rate_hit_[r] = tick_here && k >= 0 && k % rates[r].period_ticks == 0;
    hits_[r] += rate_hit_[r];
  }
  // 1. outputs of every block due now, in sorted order
  due_now_.clear();
  for (int b : diagram_.execution_order())
    if (due(b)) due_now_.push_back(b);
  compute_outputs(due_now_, context_.t, context_.x.data());
  // 2. no NaN or Inf goes further
  check_finite(due_now_);
  // 3. discrete updates
  double* signals = context_.signals.data();
  for (int b : update_blocks_) {
    if (!due(b)) continue;
    const BlockLayout& L = diagram_.layout(b);
    diagram_.block(b).update(BlockContext(context_.t, signals, L, context_.x.data(), context_.xd.data(), context_.work.data()),
                             Vector(context_.xd.data() + L.xd_offset, L.xd_size));
  }
  // 4. observers
  const auto& recs = diagram_.recorders();
  for (std::size_t i = 0; i < recs.size(); ++i) {
    const int b = recs[i].block;
    if (!due(b)) continue;
    const BlockLayout& L = diagram_.layout(b);
    std::size_t n = 0;
    for (std::size_t p = 0; p < L.input_offset.size(); ++p)
      for (int e = 0; e < L.input_width[p]; ++e) row_[n++] = signals[L.input_offset[p] + e];
    const std::span<const double> row(row_.data(), n);
    for (Observer* o : observers_) o->on_record(static_cast<int>(i), context_.t, row);
  }
  ++major_steps_;
}

std::vector<std::pair<std::string, double>> Simulator::metrics() const {
  std::vector<std::pair<std::string, double>> out;
  std::vector<Block::Metric> m;
  for (int b = 0; b < diagram_.num_blocks(); ++b) {
    m.clear();
    const BlockLayout& L = diagram_.layout(b);
    // report_metrics only reads; BlockContext carries a writable signal pointer for output().
    diagram_.block(b).report_metrics(
        BlockContext(context_.t, const_cast<double*>(context_.signals.data()), L, context_.x.data(), context_.xd.data(),
                     const_cast<double*>(context_.work.data())),
        m);
    for (const auto& x : m) out.emplace_back(x.name.empty() ? diagram_.block(b).id() : diagram_.block(b).id() + "." + x.name, x.value);
  }
  return out;
}

void Simulator::advance_to(double t_stop) {
  initialize();
  t_stop = std::min(t_stop, settings_.t_end);
  const double base = diagram_.base_period();
  const bool integrate = diagram_.continuous_state_size() > 0 || diagram_.has_continuous_blocks();
  while (context_.t < t_stop) {
    if (stop_requested_.load(std::memory_order_relaxed)) {
      stopped_ = true;
      return;
    }
    // Next major time: the next discrete hit, a block's time event, or t_stop.
    double target = t_stop;
    bool target_is_tick = false;
    long long target_tick = 0;
    if (base > 0.0) {
      const long long k = next_event_tick(context_.tick);
      if (k < end_tick_) {
        const double tk = static_cast<double>(k) * base;
        if (tk <= target) {
          target = tk;
          target_is_tick = true;
          target_tick = k;
        }
      }
    }
    for (int b : diagram_.time_event_blocks()) {
      const double te = diagram_.block(b).next_time_event(context_.t);
      if (!(te > context_.t)) continue;
      const double slack = 1e-12 * std::max(1.0, std::fabs(te));
      if (te < target - slack) {
        target = te;
        target_is_tick = false;
      }
    }
    double reached = target;
    if (integrate) {
      reached = solver_->step(*derivatives_, context_.t, target, context_.x);
    }
    ++steps_;
    if (reached >= target) {
      context_.t = target;
      if (target_is_tick) {
        context_.tick = target_tick;
        context_.at_tick = true;
      } else {
        context_.at_tick = false;
      }
    } else {
      context_.t = reached;
      context_.at_tick = false;
    }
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
    major_step();
    if (progress_ && (major_steps_ & 4095) == 0) progress_(context_.t);
  }
}

}  // namespace blockflow
