#pragma once
// A built, checked, immutable diagram: blocks, their sorted execution order, state and signal
// layout, and the resolved sample times. Made by DiagramBuilder; run by Simulator.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "blockflow/block.h"
#include "blockflow/context.h"

namespace blockflow {

// A discrete rate, in integer ticks of the diagram's base period.
struct Rate {
  double period = 0.0, offset = 0.0;  // s
  long long period_ticks = 1, offset_ticks = 0;
};

inline constexpr int kRateContinuous = -1;
inline constexpr int kRateConstant = -2;
inline constexpr int kRateFixedInMinorStep = -3;

struct Connection {
  int from_block, from_port, to_block, to_port;
};

struct Recorder {
  int block;
  std::string id;
  std::vector<std::string> columns;  // one per input element
};

class Diagram {
 public:
  const std::string& name() const { return name_; }
  int num_blocks() const { return static_cast<int>(blocks_.size()); }
  const Block& block(int i) const { return *blocks_[i]; }
  const BlockLayout& layout(int i) const { return layouts_[i]; }
  int find_block(const std::string& id) const;  // -1 when absent
  // Rate of block i: kRateContinuous, kRateConstant, kRateFixedInMinorStep, or an index into rates().
  int rate_of(int i) const { return block_rate_[i]; }
  const std::vector<Rate>& rates() const { return rates_; }
  double base_period() const { return base_period_; }  // 0 when there are no discrete rates
  // The time of base tick k. When every period and offset is a short decimal (0.15, 0.3, 1e-3)
  // the base is an exact fraction num / den and this is the double nearest k num / den (3 ticks
  // of 0.15 are 0.45, where 3 * 0.15 is 0.44999999999999996); otherwise k * base_period().
  bool exact_ticks() const { return tick_den_ > 0; }  // tick_time is the decimal itself
  double tick_time(long long k) const {
    if (tick_den_ > 0 && k <= kExactTicks / tick_num_)
      return static_cast<double>(k * tick_num_) / static_cast<double>(tick_den_);
    return static_cast<double>(k) * base_period_;
  }
  // What sets the base tick, for messages: "block 'h' (zero_order_hold)'s period, 0.01 s" (the
  // block that declares the shortest period or offset); "" when there are no discrete rates.
  const std::string& base_tick_source() const { return base_tick_source_; }
  const std::vector<int>& execution_order() const { return order_; }
  const std::vector<Connection>& connections() const { return connections_; }
  const std::vector<Recorder>& recorders() const { return recorders_; }
  int signal_size() const { return signal_size_; }
  int continuous_state_size() const { return x_size_; }
  int discrete_state_size() const { return xd_size_; }
  bool has_continuous_blocks() const { return has_continuous_blocks_; }
  const std::vector<int>& time_event_blocks() const { return time_event_blocks_; }
  // "block.port" and, for element e of a vector signal, "block.port[e]".
  std::string output_name(int block, int port) const;

  // The line of a JSON pointer in the diagram file this was built from (0: unknown, or built
  // in code), for messages about the diagram made after it was built.
  int line_of(const std::string& pointer) const { return line_of_ && !pointer.empty() ? line_of_(pointer) : 0; }

  // A fresh Context: t = 0, initial states from each block's initialize(), zero signals.
  // Throws DiagramError block.failed (at the block's JSON pointer) when a block's
  // initialize() or initial_outputs() throws.
  Context make_context() const;

 private:
  friend class DiagramBuilder;
  Diagram() = default;
  // Declared first, so destroyed last: the plugin libraries whose code the blocks run (their
  // vtables, their destructors) stay loaded until every block is gone.
  std::vector<std::shared_ptr<void>> keep_alive_;
  std::string name_;
  std::vector<std::unique_ptr<Block>> blocks_;
  std::vector<std::string> block_pointers_;  // "/blocks/3"; empty for a block added in code
  std::function<int(const std::string&)> line_of_;
  std::vector<BlockLayout> layouts_;
  std::vector<int> packed_layouts_;  // what each BlockLayout::packed points into
  std::vector<int> block_rate_;
  std::vector<Rate> rates_;
  double base_period_ = 0.0;
  // The base as an exact fraction (tick_time), den 0 when it is not one.
  static constexpr long long kExactTicks = 9007199254740992LL;  // 2^53: k num is exact
  long long tick_num_ = 0, tick_den_ = 0;
  std::string base_tick_source_;
  std::vector<int> order_;
  std::vector<Connection> connections_;
  std::vector<Recorder> recorders_;
  int signal_size_ = 0, x_size_ = 0, xd_size_ = 0, work_size_ = 0;
  bool has_continuous_blocks_ = false;
  std::vector<int> time_event_blocks_;  // blocks with sample time fixed_in_minor_step
};

}  // namespace blockflow
