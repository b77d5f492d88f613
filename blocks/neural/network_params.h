#pragma once
// The parameters every RTNN block (rtnn_identifier, fb_controller, ff_controller) shares: its
// topology, learning rates, J's bound, and where its initial weights come from.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "blockflow/registry.h"
#include "neural/rtnn.h"

namespace blockflow::blocks::rtnn {

struct NetworkParams {
  Shape shape;
  double eta = 0.01, alpha = 0.01, J_max = 0.999;
  SampleTime sample_time = SampleTime::discrete(0.01);  // from period and offset
  // The initial weights and zero momentum memories, laid out as a Net (2·weights() values).
  Eigen::VectorXd initial;
};

// The schema entries, with these defaults for the initial-weight ranges and M.
std::vector<ParamSpec> network_param_specs(const Ranges& defaults, int default_M);

// Reads and checks them; draws or loads the initial weights. Throws ParamError.
NetworkParams read_network_params(const BlockConfig& config);

}  // namespace blockflow::blocks::rtnn
