#pragma once
// All the numbers of a simulation that change: time, continuous state, discrete state and the
// signal buffer. A Context is a value: copy it to reset, replay, or branch a run.
#include <Eigen/Dense>

namespace blockflow {

class Context {
 public:
  double time() const { return t; }

  double t = 0.0;
  // The last base tick reached exactly (the major step at t is a tick when at_tick is true).
  long long tick = 0;
  bool at_tick = true;
  Eigen::VectorXd x;        // continuous state, all blocks, at their layout offsets
  Eigen::VectorXd xd;       // discrete state
  Eigen::VectorXd signals;  // every output port's value
  Eigen::VectorXd work;     // blocks' scratch (Block::set_work_size); not state
};

}  // namespace blockflow
