#include "blockflow/diagram.h"

#include "blockflow/errors.h"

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
  int b = 0;
  const char* call = "initialize";
  const auto failed = [&](const std::string& what) {
    const Block& blk = *blocks_[b];
    const std::string& pointer = block_pointers_[b];
    return DiagramError(std::vector<Diagnostic>{
        {"block.failed", pointer, "block '" + blk.id() + "' (" + blk.type() + "): " + call + "() threw" + what,
         line_of(pointer)}});
  };
  try {
    for (b = 0; b < num_blocks(); ++b) {
      const BlockLayout& L = layouts_[b];
      blocks_[b]->initialize(Vector(c.x.data() + L.x_offset, L.x_size), Vector(c.xd.data() + L.xd_offset, L.xd_size));
    }
    call = "initial_outputs";
    for (b = 0; b < num_blocks(); ++b)
      blocks_[b]->initial_outputs(BlockContext(c.t, c.signals.data(), layouts_[b], c.x.data(), c.xd.data(), c.work.data()));
  } catch (const std::exception& e) {
    throw failed(std::string(": ") + e.what());
  } catch (...) {
    throw failed(" an exception that is not a std::exception");
  }
  return c;
}

}  // namespace blockflow
