#pragma once
// Blocks written for the engine's own tests, so that they do not depend on the built-in library.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "blockflow/block.h"

namespace blockflow::testing {

// x' = A x, y = x. Continuous.
class LinearOde : public Block {
 public:
  LinearOde(Eigen::MatrixXd A, Eigen::VectorXd x0) : A_(std::move(A)), x0_(std::move(x0)) {
    add_output("y", static_cast<int>(x0_.size()));
    set_continuous_state_size(static_cast<int>(x0_.size()));
    set_sample_time(SampleTime::continuous());
  }
  void initialize(Vector x0, Vector) const override { x0 = x0_; }
  void output(const BlockContext& c) const override { c.out(0) = c.x(); }
  void derivatives(const BlockContext& c, Vector xdot) const override { xdot = A_ * c.x(); }

 private:
  Eigen::MatrixXd A_;
  Eigen::VectorXd x0_;
};

// Counts its hits: xd <- xd + 1 at each hit; y = xd.
class Counter : public Block {
 public:
  explicit Counter(SampleTime st) {
    add_output("y", 1);
    set_discrete_state_size(1);
    set_sample_time(st);
  }
  void output(const BlockContext& c) const override { c.out(0) = c.xd(); }
  void update(const BlockContext&, Vector xd) const override { xd[0] += 1.0; }
};

// y = k u, direct feedthrough, inherited rate.
class Scale : public Block {
 public:
  explicit Scale(double k) : k_(k) {
    add_input("u");
    add_output("y");
  }
  void output(const BlockContext& c) const override { c.out(0) = k_ * c.in(0); }

 private:
  double k_;
};

// Records its input at its rate.
class Probe : public Block {
 public:
  explicit Probe(SampleTime st) {
    add_input("u");
    set_sample_time(st);
  }
  void output(const BlockContext&) const override {}
  void resolve_widths(std::span<const int> w) override {
    columns_.clear();
    for (int e = 0; e < w[0]; ++e) columns_.push_back("u" + std::to_string(e));
  }
  const std::vector<std::string>* recorded_columns() const override { return &columns_; }

 private:
  std::vector<std::string> columns_;
};

// Outputs t; inherited rate would be constant, so it declares its own.
class Time : public Block {
 public:
  explicit Time(SampleTime st) {
    add_output("y", 1);
    set_sample_time(st);
  }
  void output(const BlockContext& c) const override { c.out_scalar(0) = c.time(); }
};

}  // namespace blockflow::testing
