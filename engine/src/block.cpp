#include "blockflow/block.h"

#include <algorithm>
#include <limits>

#include "blockflow/errors.h"

namespace blockflow {

void Block::initialize(Vector x0, Vector xd0) const {
  x0.setZero();
  xd0.setZero();
}

void Block::derivatives(const BlockContext&, Vector xdot) const { xdot.setZero(); }

void Block::update(const BlockContext&, Vector) const {}

void Block::report_metrics(const BlockContext&, std::vector<Metric>&) const {}

void Block::initial_outputs(const BlockContext&) const {}

double Block::next_time_event(double) const { return std::numeric_limits<double>::infinity(); }

bool is_identifier(std::string_view s) {
  const auto alpha = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; };
  return !s.empty() && s.size() <= 128 && alpha(s[0]) &&
         std::all_of(s.begin(), s.end(), [&](char c) { return alpha(c) || (c >= '0' && c <= '9'); });
}

namespace {
// Port names are written in connections as "block.port": identifiers.
void check_port_name(const std::string& name, const char* kind) {
  if (!is_identifier(name))
    throw BlockError(std::string("the block type declares ") + kind + " \"" + name +
                         "\", which is not an identifier (letters, digits and '_'): connections could not name it",
                     "block.failed");
}
}  // namespace

int Block::add_input(std::string name, int width) {
  check_port_name(name, "input");
  if (num_inputs() >= kMaxPortsPerBlock)
    throw BlockError("a block may have at most " + std::to_string(kMaxPortsPerBlock) + " inputs", "block.too_many_ports");
  d_->inputs.push_back({std::move(name), width});
  return num_inputs() - 1;
}

int Block::add_output(std::string name, int width) {
  check_port_name(name, "output");
  if (num_outputs() >= kMaxPortsPerBlock)
    throw BlockError("a block may have at most " + std::to_string(kMaxPortsPerBlock) + " outputs", "block.too_many_ports");
  d_->outputs.push_back({std::move(name), width});
  return num_outputs() - 1;
}

void Block::set_direct_feedthrough(int input, int output, bool feeds) {
  auto key = std::make_pair(input, output);
  auto it = std::find(d_->no_feedthrough_pairs.begin(), d_->no_feedthrough_pairs.end(), key);
  if (!feeds && it == d_->no_feedthrough_pairs.end()) d_->no_feedthrough_pairs.push_back(key);
  if (feeds && it != d_->no_feedthrough_pairs.end()) d_->no_feedthrough_pairs.erase(it);
}

bool Block::has_direct_feedthrough(int input, int output) const {
  if (d_->no_feedthrough) return false;
  return std::find(d_->no_feedthrough_pairs.begin(), d_->no_feedthrough_pairs.end(), std::make_pair(input, output)) ==
         d_->no_feedthrough_pairs.end();
}

int Block::input_index(std::string_view name) const {
  for (int i = 0; i < num_inputs(); ++i)
    if (d_->inputs[i].name == name) return i;
  return -1;
}

int Block::output_index(std::string_view name) const {
  for (int i = 0; i < num_outputs(); ++i)
    if (d_->outputs[i].name == name) return i;
  return -1;
}

int Block::common_input_width(std::span<const int> widths, bool allow_scalar_expansion) const {
  int w = kInheritWidth;
  for (int x : widths) {
    if (x == kInheritWidth) continue;
    if (w == kInheritWidth || (allow_scalar_expansion && w == 1)) {
      w = x;
    } else if (x != w && !(allow_scalar_expansion && x == 1)) {
      std::string list;
      for (std::size_t i = 0; i < widths.size(); ++i) {
        if (widths[i] == kInheritWidth) continue;
        if (!list.empty()) list += ", ";
        list += d_->inputs[i].name + " width " + std::to_string(widths[i]);
      }
      throw BlockError("inputs must have equal widths" + std::string(allow_scalar_expansion ? " (or width 1)" : "") +
                           ", got " + list,
                       "connect.width");
    }
  }
  return w;
}

void Block::resolve_widths(std::span<const int> input_widths) {
  // Outputs of declared widths: nothing to infer, and the inputs need not agree with each other.
  bool inherits = false;
  for (const Port& p : d_->outputs) inherits = inherits || p.width == kInheritWidth;
  if (inherits) resolve_elementwise_widths(input_widths, false);
}

void Block::resolve_elementwise_widths(std::span<const int> input_widths, bool scalar_expansion) {
  const int w = common_input_width(input_widths, scalar_expansion);
  if (w == kInheritWidth) return;
  for (int i = 0; i < num_outputs(); ++i)
    if (d_->outputs[i].width == kInheritWidth) d_->outputs[i].width = w;
}

}  // namespace blockflow
