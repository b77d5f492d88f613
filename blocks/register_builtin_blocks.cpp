#include "builtin_blocks.h"

namespace blockflow {

// The built-in types go through Registry::add exactly as a plugin's do, so a plugin that
// reuses a built-in name gets the same "registry.duplicate" diagnostic either way.
void register_builtin_blocks(Registry& registry) {
  blocks::register_constant(registry);
  blocks::register_step(registry);
  blocks::register_sine(registry);
  blocks::register_clock(registry);

  blocks::register_gain(registry);
  blocks::register_sum(registry);
  blocks::register_product(registry);
  blocks::register_saturation(registry);
  blocks::register_mux(registry);
  blocks::register_demux(registry);

  blocks::register_unit_delay(registry);
  blocks::register_zero_order_hold(registry);
  blocks::register_discrete_transfer_function(registry);

  blocks::register_integrator(registry);
  blocks::register_state_space(registry);
  blocks::register_transfer_function(registry);

  blocks::register_scope(registry);
  blocks::register_mse(registry);

  blocks::register_dc_motor(registry);
  blocks::register_backlash(registry);
  blocks::register_pid(registry);

  blocks::register_weighted_sum(registry);
  blocks::register_fuzzifier(registry);
  blocks::register_rtnn_identifier(registry);
  blocks::register_fb_controller(registry);
  blocks::register_ff_controller(registry);
  blocks::register_indirect_control(registry);
}

}  // namespace blockflow
