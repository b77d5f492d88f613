#include "neural/fuzzifier.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "block_util.h"
#include "builtin_blocks.h"

namespace blockflow::blocks {

Fuzzifier::Fuzzifier(const Params& p) : sigma_(p.number("sigma")) {
  const std::string m = p.string("membership");
  kind_ = m == "triangular" ? Kind::Triangular : m == "gaussian" ? Kind::Gaussian : Kind::Crisp;
  const Eigen::VectorXd c = p.vector("centers");
  if (c.size() < 1) throw ParamError("centers", "expected at least one center");
  for (int i = 0; i < c.size(); ++i) {
    if (!std::isfinite(c(i))) throw ParamError("centers", "expected finite numbers");
    for (int j = 0; j < i; ++j)
      if (c(j) == c(i)) throw ParamError("centers", "expected distinct centers, got " + num(c(i)) + " twice");
    centers_.push_back(c(i));
  }
  // The memberships divide by differences of centers (and of v and a center): a span that
  // overflows to infinity would give silently wrong weights.
  const auto [lo, hi] = std::minmax_element(centers_.begin(), centers_.end());
  if (!std::isfinite(*hi - *lo))
    throw ParamError("centers", "expected centers less than 1.8e308 apart (their differences are divided by), got " +
                                    num(*lo) + " and " + num(*hi));
  order_.resize(centers_.size());
  std::iota(order_.begin(), order_.end(), 0);
  std::sort(order_.begin(), order_.end(), [&](int a, int b) { return centers_[a] < centers_[b]; });
  add_input("v", 1);
  add_output("w", static_cast<int>(centers_.size()));
}

// Distances halved: v − c overflows for a v far outside the centers (1e308 against −9e307),
// v / 2 − c / 2 cannot, and halving keeps their order.
int Fuzzifier::nearest(double v) const {
  int best = 0;
  const auto distance = [&](int i) { return std::fabs(0.5 * v - 0.5 * centers_[i]); };
  for (int i = 1; i < static_cast<int>(centers_.size()); ++i)
    if (distance(i) < distance(best)) best = i;
  return best;
}

void Fuzzifier::output(const BlockContext& ctx) const {
  const double v = ctx.in_scalar(0);
  Vector w = ctx.out(0);
  w.setZero();
  const int P = static_cast<int>(centers_.size());
  switch (kind_) {
    case Kind::Crisp:
      w(nearest(v)) = 1.0;
      return;
    case Kind::Triangular: {
      if (v <= centers_[order_.front()]) {
        w(order_.front()) = 1.0;
        return;
      }
      if (v >= centers_[order_.back()]) {
        w(order_.back()) = 1.0;
        return;
      }
      for (int k = 0; k + 1 < P; ++k) {
        const int a = order_[k], b = order_[k + 1];
        if (v <= centers_[b]) {
          const double wa = (centers_[b] - v) / (centers_[b] - centers_[a]);
          w(a) = wa;
          w(b) = 1.0 - wa;
          return;
        }
      }
      return;
    }
    case Kind::Gaussian: {
      double sum = 0.0;
      for (int i = 0; i < P; ++i) {
        const double d = (v - centers_[i]) / sigma_;
        w(i) = std::exp(-0.5 * d * d);
        sum += w(i);
      }
      if (sum > 0.0 && std::isfinite(sum)) {
        w /= sum;
      } else {
        w.setZero();
        w(nearest(v)) = 1.0;
      }
      return;
    }
  }
}

void register_fuzzifier(Registry& registry) {
  BlockTypeInfo info;
  info.type = "fuzzifier";
  info.category = "neural";
  info.doc =
      "Rule weights of a fuzzy multi-model (SPEC S8): w (one per center) sums to 1. crisp: 1 for the nearest "
      "center (ties: the first listed), so the default centers [1, -1] are the paper's sign rules (w1 = 1 for "
      "v >= 0, w2 = 1 for v < 0). triangular: a partition of unity over the sorted centers, the outermost "
      "center taking 1 beyond it. gaussian: exp(-(v - c)^2 / (2 sigma^2)), normalised.";
  info.inputs = {{"v", "1", "rule variable (plant output or reference)"}};
  info.outputs = {{"w", "P", "membership weights, P = number of centers, summing to 1"}};
  info.params = {
      param("membership", ParamType::String).def("crisp").one_of({"crisp", "triangular", "gaussian"})
          .doc("shape of the memberships"),
      param("centers", ParamType::Vector).def(nlohmann::json::array({1.0, -1.0})).max_elements(1000)
          .doc("center of each rule's membership, in the unit of v; their order is the order of w"),
      param("sigma", ParamType::Number).def(1.0).positive().doc("width of the gaussian memberships, unit of v"),
  };
  info.factory = make_factory<Fuzzifier>();
  registry.add(std::move(info));
}

}  // namespace blockflow::blocks
