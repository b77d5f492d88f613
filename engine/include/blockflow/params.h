#pragma once
// Parameter schema (declared by each block type) and parameter values (handed to its factory).
//
// The schema is the one source for validating diagram files, for `blockflow blocks TYPE` and
// for the generated documentation: name, type, default, unit, constraint, one-line doc.
// Values arrive as JSON already checked against the schema, with "$name" references resolved
// and defaults filled in; the accessors convert them.
#include <Eigen/Dense>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace blockflow {

enum class ParamType {
  Number,   // finite double
  Integer,  // whole number (JSON number without fraction)
  Boolean,
  String,
  Vector,   // number (length 1) or array of numbers
  Matrix,   // number (1x1), array of numbers (one row, as MATLAB's [1 2 3]) or array of rows
  Strings,  // array of strings
  Any,      // any JSON value; the block checks it
};
const char* to_string(ParamType t);

// Declarative constraint, checked on every element of numbers, vectors and matrices.
struct Constraint {
  std::optional<double> min, max;
  bool min_exclusive = false, max_exclusive = false;
  std::vector<std::string> choices;  // strings only
  std::optional<int> max_elements;   // vectors, matrices and string lists

  static Constraint none() { return {}; }
  static Constraint positive() { Constraint c; c.min = 0.0; c.min_exclusive = true; return c; }
  static Constraint nonnegative() { Constraint c; c.min = 0.0; return c; }
  static Constraint at_least(double v) { Constraint c; c.min = v; return c; }
  static Constraint range(double lo, double hi) { Constraint c; c.min = lo; c.max = hi; return c; }
  static Constraint one_of(std::vector<std::string> v) { Constraint c; c.choices = std::move(v); return c; }
  bool empty() const { return !min && !max && choices.empty() && !max_elements; }
  std::string describe() const;  // "> 0", "in [0, 1]", "one of: a, b"
};

struct ParamSpec {
  std::string name;
  ParamType type = ParamType::Number;
  std::optional<nlohmann::json> default_value;  // absent: required, unless `optional`
  std::string unit;                             // "s", "V", "rad/s", "" for dimensionless
  std::string doc;                              // one line
  Constraint constraint;
  bool optional = false;  // may be left out with no default (the block then decides)
};

// Fluent helpers so a block type's schema reads as a table:
//   param("period", ParamType::Number).unit("s").positive().doc("sample period")
class ParamBuilder {
 public:
  ParamBuilder(std::string name, ParamType type) { spec_.name = std::move(name); spec_.type = type; }
  ParamBuilder& def(nlohmann::json v) { spec_.default_value = std::move(v); return *this; }
  ParamBuilder& unit(std::string u) { spec_.unit = std::move(u); return *this; }
  ParamBuilder& doc(std::string d) { spec_.doc = std::move(d); return *this; }
  ParamBuilder& positive() { spec_.constraint.min = 0.0; spec_.constraint.min_exclusive = true; return *this; }
  ParamBuilder& nonnegative() { spec_.constraint.min = 0.0; return *this; }
  ParamBuilder& min(double v, bool exclusive = false) { spec_.constraint.min = v; spec_.constraint.min_exclusive = exclusive; return *this; }
  ParamBuilder& max(double v, bool exclusive = false) { spec_.constraint.max = v; spec_.constraint.max_exclusive = exclusive; return *this; }
  ParamBuilder& one_of(std::vector<std::string> v) { spec_.constraint.choices = std::move(v); return *this; }
  ParamBuilder& max_elements(int n) { spec_.constraint.max_elements = n; return *this; }
  ParamBuilder& optional() { spec_.optional = true; return *this; }
  operator ParamSpec() const { return spec_; }  // NOLINT: implicit on purpose
  const ParamSpec& spec() const { return spec_; }

 private:
  ParamSpec spec_;
};
inline ParamBuilder param(std::string name, ParamType type) { return ParamBuilder(std::move(name), type); }

// What a message says it got: "number -1", "string \"NaN\"", "array of 3 elements", ...
std::string describe_json(const nlohmann::json& value);

// Checks one JSON value against a spec. Returns an empty string when it is valid, otherwise the
// message ("expected number > 0, got -1").
std::string check_param_value(const ParamSpec& spec, const nlohmann::json& value);

// The checked parameter values of one block instance.
class Params {
 public:
  Params() = default;
  explicit Params(nlohmann::json values) : values_(std::move(values)) {}

  bool has(const std::string& name) const;  // present (given or defaulted)
  double number(const std::string& name) const;
  int integer(const std::string& name) const;
  bool boolean(const std::string& name) const;
  std::string string(const std::string& name) const;
  std::vector<std::string> strings(const std::string& name) const;
  Eigen::VectorXd vector(const std::string& name) const;
  Eigen::MatrixXd matrix(const std::string& name) const;
  const nlohmann::json& json(const std::string& name) const;
  const nlohmann::json& all() const { return values_; }

 private:
  const nlohmann::json& at(const std::string& name) const;
  nlohmann::json values_ = nlohmann::json::object();
};

// JSON -> Eigen, for values already checked as Vector / Matrix.
Eigen::VectorXd json_to_vector(const nlohmann::json& v);
Eigen::MatrixXd json_to_matrix(const nlohmann::json& v);

}  // namespace blockflow
