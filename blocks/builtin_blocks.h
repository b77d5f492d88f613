#pragma once
// One registration function per built-in block type; register_builtin_blocks() calls them all.
// Each is defined in the block's own .cpp, next to the class, so a type's schema and its code
// are read together.
#include "blockflow/registry.h"

namespace blockflow::blocks {

// sources
void register_constant(Registry& registry);
void register_step(Registry& registry);
void register_sine(Registry& registry);
void register_clock(Registry& registry);
// math
void register_gain(Registry& registry);
void register_sum(Registry& registry);
void register_product(Registry& registry);
void register_saturation(Registry& registry);
void register_mux(Registry& registry);
void register_demux(Registry& registry);
// discrete
void register_unit_delay(Registry& registry);
void register_zero_order_hold(Registry& registry);
void register_discrete_transfer_function(Registry& registry);
// continuous
void register_integrator(Registry& registry);
void register_state_space(Registry& registry);
void register_transfer_function(Registry& registry);
// sinks
void register_scope(Registry& registry);
void register_mse(Registry& registry);
// the paper's plant and its baseline controller
void register_dc_motor(Registry& registry);
void register_backlash(Registry& registry);
void register_pid(Registry& registry);
// the paper's neural multi-model (blocks/neural)
void register_weighted_sum(Registry& registry);
void register_fuzzifier(Registry& registry);
void register_rtnn_identifier(Registry& registry);
void register_fb_controller(Registry& registry);
void register_ff_controller(Registry& registry);
void register_indirect_control(Registry& registry);

}  // namespace blockflow::blocks
