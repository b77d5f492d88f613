#pragma once
// fuzzifier: the rule weights of the fuzzy multi-model (SPEC §S8, eqs. 10–13).
//
//   input:  v (1)    the rule variable (plant output, or reference)
//   output: w (P)    membership weights, summing to 1, P = number of centers
//   rate: inherited, direct feedthrough
//
// membership = "crisp" (default): w_i = 1 for the center nearest to v, 0 for the others (ties go
// to the first listed). The default centers [1, -1] give the paper's sign rules: w_1 = 1 for
// v >= 0, w_2 = 1 for v < 0.
// "triangular": the centers sorted ascending form a partition of unity: between neighbours
// c_a <= v <= c_b, w_a = (c_b - v)/(c_b - c_a), w_b = 1 - w_a; beyond the outermost center
// that center takes 1.
// "gaussian": mu_i = exp(-(v - c_i)^2 / (2 sigma^2)), w = mu / sum(mu) (crisp when every mu
// underflows).
#include <vector>

#include "blockflow/block.h"
#include "blockflow/params.h"

namespace blockflow::blocks {

class Fuzzifier final : public Block {
 public:
  explicit Fuzzifier(const Params& params);
  void output(const BlockContext& ctx) const override;

 private:
  enum class Kind { Crisp, Triangular, Gaussian };
  int nearest(double v) const;
  Kind kind_;
  std::vector<double> centers_;
  std::vector<int> order_;  // indices of centers_ sorted by value
  double sigma_;
};

}  // namespace blockflow::blocks
