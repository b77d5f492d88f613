#include "neural/network_params.h"

#include <cmath>

#include "block_util.h"

namespace blockflow::blocks::rtnn {

namespace {
nlohmann::json pair(double lo, double hi) { return nlohmann::json::array({lo, hi}); }

void range(const Params& p, const std::string& name, double& lo, double& hi) {
  const Eigen::VectorXd v = p.vector(name);
  if (v.size() != 2 || !(v(0) <= v(1)))
    throw ParamError(name, "expected [low, high] with low <= high");
  lo = v(0);
  hi = v(1);
}
}  // namespace

std::vector<ParamSpec> network_param_specs(const Ranges& d, int default_M) {
  return {
      param("M", ParamType::Integer).def(default_M).min(1).max(1000).doc("number of inputs (width of u)"),
      param("N", ParamType::Integer).def(5).min(1).max(1000).doc("number of states (hidden neurons)"),
      param("L", ParamType::Integer).def(1).min(1).max(1000).doc("number of outputs"),
      param("eta", ParamType::Number).def(0.01).nonnegative().doc("learning rate η of eq. (5)"),
      param("alpha", ParamType::Number).def(0.01).nonnegative().doc("momentum α of eq. (5), times the previous raw correction"),
      param("J_max", ParamType::Number).def(0.999).positive().max(1.0, true)
          .doc("projection bound of eq. (4): after every update J_i is clipped to [-J_max, J_max]"),
      param("J_range", ParamType::Vector).def(pair(d.J_lo, d.J_hi)).doc("[low, high], low <= high, of the uniform initial draw of J; inside [-J_max, J_max]"),
      param("B_range", ParamType::Vector).def(pair(d.B_lo, d.B_hi)).doc("[low, high], low <= high, of the uniform initial draw of B"),
      param("C_range", ParamType::Vector).def(pair(d.C_lo, d.C_hi)).doc("[low, high], low <= high, of the uniform initial draw of C"),
      param("seed", ParamType::Integer).def(0).nonnegative().doc("seed of the initial draw (with stream), at most 2147483647"),
      param("stream", ParamType::String).optional()
          .doc("name of the random stream; absent: the block id. Two networks with the same seed and stream start "
               "with the same weights"),
      param("initial_weights", ParamType::String).optional()
          .doc("\"file.json#/json/pointer\" to an object {J, B, C} (J: N numbers, B: N rows of M, C: L rows of N); "
               "the file is relative to the diagram's folder. Replaces the random draw"),
      param("period", ParamType::Number).def(0.01).unit("s").positive().doc("sample period Tm"),
      offset_param(),
  };
}

NetworkParams read_network_params(const BlockConfig& config) {
  const Params& p = config.params;
  NetworkParams np;
  np.shape = {p.integer("M"), p.integer("N"), p.integer("L")};
  np.eta = p.number("eta");
  np.alpha = p.number("alpha");
  np.J_max = p.number("J_max");
  np.sample_time = discrete_sample_time(p);
  Ranges r{};
  range(p, "J_range", r.J_lo, r.J_hi);
  range(p, "B_range", r.B_lo, r.B_hi);
  range(p, "C_range", r.C_lo, r.C_hi);
  if (r.J_lo < -np.J_max || r.J_hi > np.J_max)
    throw ParamError("J_range", "expected a range inside [-J_max, J_max] = [" + num(-np.J_max) + ", " + num(np.J_max) +
                                    "] (eq. 4: |J_i| < 1)");
  np.initial = Eigen::VectorXd::Zero(Net::size(np.shape));
  Net net(np.initial.data(), np.shape);
  if (p.has("initial_weights")) {
    load(net, np.shape, p.string("initial_weights"), config.base_dir, "initial_weights");
    for (int n = 0; n < np.shape.N; ++n)
      if (!(std::fabs(net.J(n)) <= np.J_max))
        throw ParamError("initial_weights", p.string("initial_weights") + ": J element " + std::to_string(n) + " is " +
                                                num(net.J(n)) + "; expected |J_i| <= J_max = " + num(np.J_max) + " (eq. 4)");
  } else {
    WeightGenerator gen(static_cast<std::uint64_t>(p.integer("seed")),
                        p.has("stream") ? p.string("stream") : config.id);
    draw(net, np.shape, gen, r);
  }
  return np;
}

}  // namespace blockflow::blocks::rtnn
