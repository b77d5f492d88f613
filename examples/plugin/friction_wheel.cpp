// friction_wheel: a rotating inertia with Coulomb and viscous friction and static friction.
//
//   input   u      applied torque (N m)
//   outputs omega  angular velocity (rad/s)
//           theta  angle (rad)
//           friction  friction torque (N m), acting against u
//   state   x = [theta, omega], x(0) = [0, omega0]
//
//   J omega' = u - friction,  theta' = omega
//   moving (omega != 0):   friction = tau_c sgn(omega) + b omega
//   at rest (omega == 0):  friction = u             when |u| <= tau_c (it sticks: omega' = 0)
//                          friction = tau_c sgn(u)  otherwise          (it breaks away)
//
// The rest rule is applied where omega is exactly 0. A wheel that slows to rest under
// |u| <= tau_c crosses 0 inside a solver step, so with a fixed step it chatters around 0
// with an amplitude of at most tau_c h / J; this is the price of the discontinuous law.
#include <blockflow/plugin_api.h>

#include <cmath>
#include <utility>

namespace mechanics {

using namespace blockflow;

class FrictionWheel final : public Block {
 public:
  explicit FrictionWheel(const Params& p)
      : J_(p.number("J")), b_(p.number("b")), tau_c_(p.number("tau_c")), omega0_(p.number("omega0")) {
    add_input("u", 1);
    add_output("omega", 1);
    add_output("theta", 1);
    add_output("friction", 1);
    // omega and theta come from the state only, but friction reads u: u feeds the block's
    // outputs directly, so the block needs u before its output() (plugins.md, Direct
    // feedthrough). A loop that feeds omega back into u is therefore algebraic; close it through
    // a block without feedthrough (an integrator, a unit_delay). Left as every pair feeding.
    set_continuous_state_size(2);
    set_sample_time(SampleTime::continuous());
  }

  void initialize(Vector x0, Vector /*xd0*/) const override {
    x0[0] = 0.0;
    x0[1] = omega0_;
  }

  void output(const BlockContext& c) const override {
    c.out_scalar(0) = c.x()[1];
    c.out_scalar(1) = c.x()[0];
    c.out_scalar(2) = friction(c.in_scalar(0), c.x()[1]);
  }

  void derivatives(const BlockContext& c, Vector xdot) const override {
    const double omega = c.x()[1];
    xdot[0] = omega;
    xdot[1] = (c.in_scalar(0) - friction(c.in_scalar(0), omega)) / J_;
  }

 private:
  double friction(double u, double omega) const {
    if (omega != 0.0) return tau_c_ * (omega > 0 ? 1.0 : -1.0) + b_ * omega;
    if (std::abs(u) <= tau_c_) return u;
    return tau_c_ * (u > 0 ? 1.0 : -1.0);
  }
  double J_, b_, tau_c_, omega0_;
};

void register_blocks(Registry& registry) {
  BlockTypeInfo info;
  info.type = "friction_wheel";
  info.category = "mechanics";
  info.doc =
      "A rotating inertia with Coulomb, viscous and static friction: J omega' = u - friction, theta' = omega. "
      "Moving, friction = tau_c sgn(omega) + b omega; at rest it holds while |u| <= tau_c (friction = u) and "
      "breaks away otherwise (friction = tau_c sgn(u)).";
  info.inputs = {{"u", "1", "applied torque (N m)"}};
  info.outputs = {{"omega", "1", "angular velocity (rad/s)"},
                  {"theta", "1", "angle (rad), 0 at t = 0"},
                  {"friction", "1", "friction torque (N m)"}};
  info.params = {
      param("J", ParamType::Number).def(0.01).positive().unit("kg m^2").doc("moment of inertia"),
      param("b", ParamType::Number).def(0.1).nonnegative().unit("N m s/rad").doc("viscous friction coefficient"),
      param("tau_c", ParamType::Number).def(0.5).nonnegative().unit("N m").doc("Coulomb (and breakaway) friction torque"),
      param("omega0", ParamType::Number).def(0).unit("rad/s").doc("angular velocity at t = 0"),
  };
  info.factory = make_factory<FrictionWheel>();
  registry.add(std::move(info));
}

}  // namespace mechanics

BLOCKFLOW_PLUGIN("mechanics", "1.0.0", mechanics::register_blocks)
