#pragma once
// The Block contract. A block, once built, holds only its ports, parameters and declarations;
// everything that changes while time runs (time, continuous state, discrete state, signal
// values) lives in the Simulator's Context and reaches the block through a BlockContext.
// Every run-time method is const.
//
// A stateless block is a constructor that declares its ports and one output() method:
//
//   class Gain : public Block {
//    public:
//     explicit Gain(const Params& p) : k_(p.number("k")) { add_input("u"); add_output("y"); }
//     void output(const BlockContext& c) const override { c.out(0) = k_ * c.in(0); }
//   };
//
// Phases (see simulator.h for the loop):
//   initialize  once, before t = 0: initial continuous and discrete state (default zeros)
//   output      y = g(t, u, x, xd). Continuous blocks: at every major step and every solver stage.
//               Discrete blocks: only at their hits; the engine holds the value in between.
//   derivatives xdot = f(t, u, x, xd), continuous state only
//   update      xd <- h(t, u, x, xd), after all outputs of the major step; discrete blocks at
//               their hits, continuous blocks at every major step (i.e. after every accepted
//               solver step). Called only for blocks that declare discrete state, and always
//               after the block's output() at the same major step with no call of the block in
//               between: update() may read the outputs just computed (ctx.out) instead of
//               computing them again.
#include <Eigen/Dense>
#include <cstddef>
#include <memory>
#include <new>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "blockflow/sample_time.h"

namespace blockflow {

class CodeWriter;      // codegen.h
enum class CodePhase;  // codegen.h

inline constexpr int kInheritWidth = -1;  // port width taken from the connected signal
inline constexpr int kMaxPortsPerBlock = 10'000;  // inputs, and outputs, of one block
inline constexpr int kMaxPortWidth = 1'000'000;    // values carried by one port

using Vector = Eigen::Map<Eigen::VectorXd>;
using ConstVector = Eigen::Map<const Eigen::VectorXd>;

struct Port {
  std::string name;
  int width = kInheritWidth;
};

// Where one block's values live in the Context's flat buffers. Filled in by the builder.
struct BlockLayout {
  std::vector<int> input_offset, input_width;    // into the signal buffer (the source's output)
  std::vector<int> output_offset, output_width;  // into the signal buffer
  int x_offset = 0, x_size = 0;                  // continuous state
  int xd_offset = 0, xd_size = 0;                // discrete state
  int work_offset = 0, work_size = 0;            // scratch (Block::set_work_size)
  // The same numbers as one short run of ints, in storage the Diagram owns: what BlockContext
  // reads while time runs, one cache line for a small block where the vectors above are four
  // allocations apart. Laid out as x_offset, x_size, xd_offset, xd_size, work_offset, work_size,
  // the numbers of inputs and of outputs, then {offset, width} of each input, then of each output
  // (kPacked*). Set by the builder.
  const int* packed = nullptr;
  static constexpr int kPackedX = 0, kPackedXd = 2, kPackedWork = 4, kPackedInputs = 6, kPackedOutputs = 7,
                       kPackedPorts = 8;
};

// A block's view of the Context during one call. Cheap to make; never stored.
class BlockContext {
 public:
  // `layout` must be one a Diagram holds (Diagram::layout): the builder fills its packed form,
  // which this reads; a BlockLayout made by hand has none.
  BlockContext(double t, double* signals, const BlockLayout& layout, const double* x, const double* xd,
               double* work = nullptr)
      : BlockContext(t, signals, layout.packed, x, xd, work) {}
  // The same from a layout's packed form (BlockLayout::packed), which is what the Simulator keeps.
  BlockContext(double t, double* signals, const int* packed_layout, const double* x, const double* xd,
               double* work = nullptr)
      : t_(t), signals_(signals), layout_(packed_layout), x_(x), xd_(xd), work_(work) {}

  double time() const { return t_; }
  ConstVector in(int port) const { return ConstVector(signals_ + input(port)[0], input(port)[1]); }
  double in_scalar(int port, int element = 0) const { return signals_[input(port)[0] + element]; }
  int in_width(int port) const { return input(port)[1]; }
  // Writable in output() and initial_outputs() only.
  Vector out(int port) const { return Vector(signals_ + output(port)[0], output(port)[1]); }
  double& out_scalar(int port, int element = 0) const { return signals_[output(port)[0] + element]; }
  int out_width(int port) const { return output(port)[1]; }
  ConstVector x() const { return ConstVector(x_ + layout_[BlockLayout::kPackedX], layout_[BlockLayout::kPackedX + 1]); }
  ConstVector xd() const {
    return ConstVector(xd_ + layout_[BlockLayout::kPackedXd], layout_[BlockLayout::kPackedXd + 1]);
  }
  // The block's scratch area (Block::set_work_size), writable in output() and update().
  Vector work() const {
    return Vector(work_ + layout_[BlockLayout::kPackedWork], layout_[BlockLayout::kPackedWork + 1]);
  }

 private:
  // {offset, width} of an input or an output port.
  const int* input(int port) const { return layout_ + BlockLayout::kPackedPorts + 2 * port; }
  const int* output(int port) const {
    return layout_ + BlockLayout::kPackedPorts + 2 * (layout_[BlockLayout::kPackedInputs] + port);
  }
  double t_;
  double* signals_;
  const int* layout_;  // BlockLayout::packed
  const double* x_;
  const double* xd_;
  double* work_;
};

class Block {
 public:
  Block() = default;
  Block(const Block&) = delete;
  Block& operator=(const Block&) = delete;
  virtual ~Block() = default;

  // `new` of any block type (std::make_unique included) takes its memory from the engine's block
  // arena: blocks made one after another lie next to each other, instead of between the
  // allocations their constructors make, so that a step over many small blocks reads few cache
  // lines (docs/performance.md). `delete` gives it back; alignments up to 4096 bytes are honoured.
  // Placement and nothrow new work as usual. A block type may declare its own operator new and
  // delete (both, as C++ wants of any such pair); memory the arena did not hand out that reaches
  // this delete goes to the global operator delete.
  static void* operator new(std::size_t size);
  static void* operator new(std::size_t size, std::align_val_t align);
  static void* operator new(std::size_t size, const std::nothrow_t&) noexcept;
  static void* operator new(std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept;
  static void* operator new(std::size_t, void* where) noexcept { return where; }
  static void operator delete(void* p) noexcept;
  static void operator delete(void* p, std::align_val_t) noexcept;
  static void operator delete(void* p, const std::nothrow_t&) noexcept { operator delete(p); }
  static void operator delete(void* p, std::align_val_t align, const std::nothrow_t&) noexcept { operator delete(p, align); }
  static void operator delete(void*, void*) noexcept {}

  // --- run time (const: all changing values are in the Context) ---
  virtual void initialize(Vector x0, Vector xd0) const;
  // The outputs before the block first computes them, that is before a discrete block's first
  // hit when its offset is > 0 (a block computes its outputs at t = 0 otherwise). Called once
  // per Context, after initialize(), with the initial state; it must not read inputs (nothing
  // has computed them yet). The default leaves the outputs 0. unit_delay writes its `initial`.
  virtual void initial_outputs(const BlockContext& ctx) const;
  virtual void output(const BlockContext& ctx) const = 0;
  virtual void derivatives(const BlockContext& ctx, Vector xdot) const;
  // xd holds the current discrete state on entry; write the next one into it.
  virtual void update(const BlockContext& ctx, Vector xd) const;
  // The first time strictly after t at which this block's output switches (a step's time),
  // or +infinity. The simulator lands a major step exactly there.
  virtual double next_time_event(double t) const;

  // A block that measures something (a tracking error, a cost) reports it from its state
  // when asked (at the end of a run): each Metric appears in summary.json as
  // metrics.<block id>, or metrics.<block id>.<name> when the name is not empty.
  struct Metric {
    std::string name;
    double value;
  };
  virtual void report_metrics(const BlockContext& ctx, std::vector<Metric>& out) const;

  // Compiled mode (codegen.h, docs/compiled.md): writes C++ statements that do what output(),
  // derivatives() or update() does, for `phase`, with the names `w` gives, and returns true;
  // or returns false (the default), and the compiled code calls the method instead. Called
  // once per phase the run needs, before the run; the statements must compute the same
  // numbers to the bit as the method.
  virtual bool emit_code(CodePhase phase, CodeWriter& w) const;

  // --- build time ---
  // Called by the builder once the widths of the inputs are known (entries still kInheritWidth
  // when called early to break a width cycle: then resolve what you can, or nothing). Must give
  // every output still kInheritWidth a width (set_output_width) and may size the state.
  // Default: when some output is kInheritWidth, every such output takes the common width of the
  // known inputs, which must all be equal (BlockError otherwise); a block whose outputs all
  // have declared widths is left alone. Blocks that expand width-1 inputs (sum, product)
  // override it with common_input_width(widths, true). An output width given by an early call
  // is recomputed when all inputs are known; a different answer is reported by the builder.
  virtual void resolve_widths(std::span<const int> input_widths);
  // A recorder (scope) hands the values of its inputs to the Simulator's observers at its hits.
  // Returns one column name per input element, or nullptr when the block records nothing.
  virtual const std::vector<std::string>* recorded_columns() const { return nullptr; }

  // --- declarations, as the builder reads them ---
  const std::string& id() const { return d_->id; }
  const std::string& type() const { return d_->type; }
  int num_inputs() const { return static_cast<int>(d_->inputs.size()); }
  int num_outputs() const { return static_cast<int>(d_->outputs.size()); }
  const Port& input(int i) const { return d_->inputs[i]; }
  const Port& output_port(int i) const { return d_->outputs[i]; }
  const std::vector<Port>& inputs() const { return d_->inputs; }
  const std::vector<Port>& outputs() const { return d_->outputs; }
  int input_index(std::string_view name) const;   // -1 when there is none
  int output_index(std::string_view name) const;  // -1 when there is none
  bool has_direct_feedthrough(int input, int output) const;
  int continuous_state_size() const { return d_->x_size; }
  int discrete_state_size() const { return d_->xd_size; }
  int work_size() const { return d_->work_size; }
  const SampleTime& sample_time() const { return d_->sample_time; }

  // Identity, set by the Registry (or the DiagramBuilder) after construction.
  void set_identity(std::string id, std::string type) {
    d_->id = std::move(id);
    d_->type = std::move(type);
  }
  // Used by the builder to record resolved widths.
  void set_input_width(int i, int w) { d_->inputs[i].width = w; }
  void set_output_width(int i, int w) { d_->outputs[i].width = w; }
  // Used by the builder to record a resolved (inherited) sample time.
  void set_sample_time(SampleTime st) { d_->sample_time = st; }

 protected:
  int add_input(std::string name, int width = kInheritWidth);
  int add_output(std::string name, int width = kInheritWidth);
  // Direct feedthrough: whether output() reads an input to compute an output at the same time.
  // Every pair feeds by default. The execution order is per input, as Simulink's is: output()
  // computes all the block's outputs in one call, so an input must be computed before the block
  // when it feeds ANY output. An input breaks an algebraic loop only when no output reads it:
  // set_no_direct_feedthrough() (no input feeds any output: outputs from state only), or
  // set_direct_feedthrough(i, o, false) for every output o of input i. Declaring only some pairs
  // of an input documents them but does not change the order.
  void set_direct_feedthrough(int input, int output, bool feeds);
  void set_no_direct_feedthrough() { d_->no_feedthrough = true; }  // outputs depend on state only
  void set_continuous_state_size(int n) { d_->x_size = n; }
  void set_discrete_state_size(int n) { d_->xd_size = n; }
  // Scratch values in the Context (BlockContext::work), zero at the start. Not state: the engine
  // never reads them. Guarantee: output() at a major step (for a discrete block, at a hit) is
  // followed by update() at the same step with no call of the block in between, so output() may
  // leave there what update() needs (a learning block computes its new weights once).
  void set_work_size(int n) { d_->work_size = n; }
  // Common width of the known inputs, allowing width-1 inputs to expand; throws BlockError.
  int common_input_width(std::span<const int> input_widths, bool allow_scalar_expansion) const;
  // The default resolve_widths: every kInheritWidth output takes the common input width.
  // Blocks that expand width-1 inputs (sum, product) call it with scalar_expansion = true.
  void resolve_elementwise_widths(std::span<const int> input_widths, bool scalar_expansion);

 private:
  // Everything the builder reads lives apart from the object, so that a block's own members sit
  // next to its vtable pointer: in the step loop a small block is one cache line, not three.
  struct Declarations {
    std::string id, type;
    std::vector<Port> inputs, outputs;
    std::vector<std::pair<int, int>> no_feedthrough_pairs;
    bool no_feedthrough = false;
    int x_size = 0, xd_size = 0, work_size = 0;
    SampleTime sample_time = SampleTime::inherited();
  };
  std::unique_ptr<Declarations> d_ = std::make_unique<Declarations>();
};

// Whether `name` can be written in a diagram as a block id, a type, a parameter or a port:
// letters, digits and '_', not starting with a digit, at most 128 characters.
bool is_identifier(std::string_view name);

}  // namespace blockflow
