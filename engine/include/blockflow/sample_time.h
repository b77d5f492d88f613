#pragma once
// When a block computes. Simulink's taxonomy:
//   continuous  - outputs at every major step and at every solver stage; update() at every
//                 major step (so a block with memory, such as a backlash, updates after every
//                 accepted solver step)
//   discrete    - outputs and update() only at hits t = offset + n*period, held in between
//   inherited   - resolved by the builder from the blocks that drive the inputs: all constant
//                 -> constant, all the same discrete rate -> that rate, any continuous ->
//                 continuous, otherwise (several rates, or fixed in minor step) fixed in minor
//                 step
//   constant    - output computed once, before t = 0
//   fixed_in_minor_step - outputs and update() at every major step, held during the solver's
//                 stages (Simulink's "fixed in minor step"): piecewise-constant sources such as
//                 a step, which also ask the simulator to land a major step on their switching
//                 times (Block::next_time_event), so integrators see a clean discontinuity
// Discrete hits are counted in integer ticks of the diagram's base period (the largest period
// that divides every period and offset), never by adding floats.
#include <string>

namespace blockflow {

struct SampleTime {
  enum class Kind { Continuous, Discrete, Inherited, Constant, FixedInMinorStep };
  Kind kind = Kind::Inherited;
  double period = 0.0;  // s, discrete only
  double offset = 0.0;  // s, discrete only, 0 <= offset < period

  static SampleTime continuous() { return {Kind::Continuous, 0.0, 0.0}; }
  static SampleTime discrete(double period, double offset = 0.0) { return {Kind::Discrete, period, offset}; }
  static SampleTime inherited() { return {Kind::Inherited, 0.0, 0.0}; }
  static SampleTime constant() { return {Kind::Constant, 0.0, 0.0}; }
  static SampleTime fixed_in_minor_step() { return {Kind::FixedInMinorStep, 0.0, 0.0}; }

  bool is_continuous() const { return kind == Kind::Continuous; }
  bool is_discrete() const { return kind == Kind::Discrete; }
  bool is_inherited() const { return kind == Kind::Inherited; }
  bool is_constant() const { return kind == Kind::Constant; }
  bool is_fixed_in_minor_step() const { return kind == Kind::FixedInMinorStep; }
  std::string describe() const;
  bool operator==(const SampleTime& o) const {
    return kind == o.kind && period == o.period && offset == o.offset;
  }
};

}  // namespace blockflow
