#include "blockflow/sample_time.h"

#include <sstream>

namespace blockflow {

std::string SampleTime::describe() const {
  switch (kind) {
    case Kind::Continuous: return "continuous";
    case Kind::Inherited: return "inherited";
    case Kind::Constant: return "constant";
    case Kind::FixedInMinorStep: return "fixed in minor step";
    case Kind::Discrete: {
      std::ostringstream os;
      os.precision(12);
      os << "discrete (period " << period << " s";
      if (offset != 0.0) os << ", offset " << offset << " s";
      os << ")";
      return os.str();
    }
  }
  return "?";
}

}  // namespace blockflow
