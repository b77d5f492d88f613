#pragma once
// Helpers shared by the built-in blocks: message text and the "initial" vector convention.
// Not a block; nothing here is registered.
#include <Eigen/Dense>
#include <sstream>
#include <string>

#include "blockflow/block.h"
#include "blockflow/errors.h"
#include "blockflow/params.h"
#include "blockflow/sample_time.h"

namespace blockflow::blocks {

// Short text of a number for one-line messages ("0.1", "1e-05").
inline std::string num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// "2x3", the way every shape message in the built-in blocks spells a matrix.
inline std::string shape(const Eigen::MatrixXd& m) {
  return std::to_string(m.rows()) + "x" + std::to_string(m.cols());
}

// A block whose state starts at `initial` (unit_delay, integrator) takes its width from it when
// it has more than one element; a single element is broadcast over whatever width u brings, so
// the common "initial": 0 works for any signal.
inline int width_from_initial(const Eigen::VectorXd& initial) {
  return initial.size() > 1 ? static_cast<int>(initial.size()) : kInheritWidth;
}

inline void fill_initial(Vector dst, const Eigen::VectorXd& initial) {
  if (initial.size() == 1) {
    dst.setConstant(initial(0));
  } else {
    dst = initial;
  }
}

// A discrete rate hits at offset + n*period; an offset of a whole period or more would just be
// another way of writing a smaller one, and the engine's rates require 0 <= offset < period.
inline void check_offset(double period, double offset) {
  if (offset >= period) {
    throw ParamError("offset", "expected offset < period (" + num(period) + " s), got " + num(offset) + " s");
  }
}

// The `offset` parameter every discrete block declares beside its `period` (whose text says
// what the period is for, so each block writes that one itself).
inline ParamSpec offset_param() {
  return param("offset", ParamType::Number).def(0).unit("s").nonnegative().doc("time of the first hit, < period");
}

// A discrete block's sample time from its `period` and `offset` parameters, the offset checked.
inline SampleTime discrete_sample_time(const Params& p) {
  const double period = p.number("period"), offset = p.number("offset");
  check_offset(period, offset);
  return SampleTime::discrete(period, offset);
}

}  // namespace blockflow::blocks
