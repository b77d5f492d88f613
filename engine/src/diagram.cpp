#include "blockflow/diagram.h"

namespace blockflow {

int Diagram::find_block(const std::string& id) const {
  for (int i = 0; i < num_blocks(); ++i)
    if (blocks_[i]->id() == id) return i;
  return -1;
}

std::string Diagram::output_name(int block, int port) const {
  return blocks_[block]->id() + "." + blocks_[block]->output_port(port).name;
}

Context Diagram::make_context() const {
  Context c;
  c.t = 0.0;
  c.tick = 0;
  c.at_tick = true;
  c.x = Eigen::VectorXd::Zero(x_size_);
  c.xd = Eigen::VectorXd::Zero(xd_size_);
  c.signals = Eigen::VectorXd::Zero(signal_size_);
  c.work = Eigen::VectorXd::Zero(work_size_);
  for (int b = 0; b < num_blocks(); ++b) {
    const BlockLayout& L = layouts_[b];
    blocks_[b]->initialize(Vector(c.x.data() + L.x_offset, L.x_size), Vector(c.xd.data() + L.xd_offset, L.xd_size));
  }
  for (int b = 0; b < num_blocks(); ++b)
    blocks_[b]->initial_outputs(BlockContext(c.t, c.signals.data(), layouts_[b], c.x.data(), c.xd.data(), c.work.data()));
  return c;
}

}  // namespace blockflow
