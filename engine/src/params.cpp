#include "blockflow/params.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "blockflow/errors.h"

namespace blockflow {

namespace {

constexpr std::size_t kMaxElements = 1'000'000;  // no parameter may ask for more

std::string num(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}


std::string check_element(const Constraint& c, double x) {
  if (!std::isfinite(x)) return "a finite number";
  if (c.min && (x < *c.min || (c.min_exclusive && x == *c.min))) return c.describe();
  if (c.max && (x > *c.max || (c.max_exclusive && x == *c.max))) return c.describe();
  return {};
}

std::string expected(const ParamSpec& spec) {
  std::string e = to_string(spec.type);
  std::string c = spec.constraint.describe();
  if (!c.empty()) e += " " + c;
  return e;
}

}  // namespace

const char* to_string(ParamType t) {
  switch (t) {
    case ParamType::Number: return "number";
    case ParamType::Integer: return "integer";
    case ParamType::Boolean: return "boolean";
    case ParamType::String: return "string";
    case ParamType::Vector: return "vector (number or array of numbers)";
    case ParamType::Matrix: return "matrix (number, array of numbers, or array of rows)";
    case ParamType::Strings: return "array of strings";
    case ParamType::Any: return "value";
  }
  return "?";
}

std::string Constraint::describe() const {
  std::string s;
  if (!choices.empty()) {
    s = "one of: ";
    for (std::size_t i = 0; i < choices.size(); ++i) s += (i ? ", " : "") + choices[i];
    return s;
  }
  if (min && max) {
    s = std::string("in ") + (min_exclusive ? "(" : "[") + num(*min) + ", " + num(*max) + (max_exclusive ? ")" : "]");
  } else if (min) {
    s = std::string(min_exclusive ? "> " : ">= ") + num(*min);
  } else if (max) {
    s = std::string(max_exclusive ? "< " : "<= ") + num(*max);
  }
  if (max_elements) s += (s.empty() ? "" : "; ") + std::string("at most ") + std::to_string(*max_elements) + " elements";
  return s;
}

// "number -1", "string \"NaN\"", "array of 3 elements", ...
std::string describe_json(const nlohmann::json& v) {
  switch (v.type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::boolean: return std::string("boolean ") + (v.get<bool>() ? "true" : "false");
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
    case nlohmann::json::value_t::number_float: return "number " + v.dump();
    case nlohmann::json::value_t::string: {
      std::string s = v.get<std::string>();
      if (s.size() > 40) s = s.substr(0, 40) + "...";
      return "string " + nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    }
    case nlohmann::json::value_t::array: return "array of " + std::to_string(v.size()) + " elements";
    case nlohmann::json::value_t::object: return "object";
    default: return "value";
  }
}

std::string check_param_value(const ParamSpec& spec, const nlohmann::json& v) {
  const Constraint& c = spec.constraint;
  auto fail = [&](const std::string& what) { return "expected " + what + ", got " + describe_json(v); };
  auto check_count = [&](std::size_t n) -> std::string {
    std::size_t cap = c.max_elements ? static_cast<std::size_t>(*c.max_elements) : kMaxElements;
    if (n > cap) return "expected at most " + std::to_string(cap) + " elements, got " + std::to_string(n);
    return {};
  };
  switch (spec.type) {
    case ParamType::Any: return {};
    case ParamType::Boolean:
      return v.is_boolean() ? std::string() : fail("boolean");
    case ParamType::String: {
      if (!v.is_string()) return fail("string");
      if (!c.choices.empty()) {
        const auto s = v.get<std::string>();
        for (const auto& ch : c.choices)
          if (ch == s) return {};
        return fail(c.describe());
      }
      return {};
    }
    case ParamType::Strings: {
      if (!v.is_array()) return fail("array of strings");
      if (auto e = check_count(v.size()); !e.empty()) return e;
      for (std::size_t i = 0; i < v.size(); ++i)
        if (!v[i].is_string()) return "expected array of strings, element " + std::to_string(i) + " is " + describe_json(v[i]);
      return {};
    }
    case ParamType::Number:
    case ParamType::Integer: {
      if (!v.is_number()) return fail(expected(spec));
      double x = v.get<double>();
      if (spec.type == ParamType::Integer && (!std::isfinite(x) || std::floor(x) != x)) return fail(expected(spec));
      if (spec.type == ParamType::Integer && std::fabs(x) > 2147483647.0)
        return fail(expected(spec) + " (an integer parameter is at most 2147483647 in magnitude)");
      if (!check_element(c, x).empty()) return fail(expected(spec));
      return {};
    }
    case ParamType::Vector: {
      if (v.is_number()) return check_element(c, v.get<double>()).empty() ? std::string() : fail(expected(spec));
      if (!v.is_array() || v.empty()) return fail(expected(spec));
      if (auto e = check_count(v.size()); !e.empty()) return e;
      for (std::size_t i = 0; i < v.size(); ++i) {
        if (!v[i].is_number()) return "expected " + expected(spec) + ", element " + std::to_string(i) + " is " + describe_json(v[i]);
        if (auto e = check_element(c, v[i].get<double>()); !e.empty())
          return "expected every element " + e + ", element " + std::to_string(i) + " is " + v[i].dump();
      }
      return {};
    }
    case ParamType::Matrix: {
      if (v.is_number()) return check_element(c, v.get<double>()).empty() ? std::string() : fail(expected(spec));
      if (!v.is_array() || v.empty()) return fail(expected(spec));
      const bool rows = v[0].is_array();
      const std::size_t cols = rows ? v[0].size() : v.size();
      if (cols == 0) return fail(expected(spec));
      if (auto e = check_count(rows ? v.size() * cols : cols); !e.empty()) return e;
      for (std::size_t i = 0; i < (rows ? v.size() : 1); ++i) {
        const nlohmann::json& row = rows ? v[i] : v;
        if (!row.is_array() || row.size() != cols)
          return "expected a matrix with rows of equal length (" + std::to_string(cols) + "), row " + std::to_string(i) +
                 " is " + describe_json(row);
        for (std::size_t j = 0; j < cols; ++j) {
          if (!row[j].is_number())
            return "expected a matrix of numbers, element [" + std::to_string(i) + "][" + std::to_string(j) + "] is " +
                   describe_json(row[j]);
          if (auto e = check_element(c, row[j].get<double>()); !e.empty())
            return "expected every element " + e + ", element [" + std::to_string(i) + "][" + std::to_string(j) +
                   "] is " + row[j].dump();
        }
      }
      return {};
    }
  }
  return {};
}

Eigen::VectorXd json_to_vector(const nlohmann::json& v) {
  if (v.is_number()) return Eigen::VectorXd::Constant(1, v.get<double>());
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) out(static_cast<Eigen::Index>(i)) = v[i].get<double>();
  return out;
}

Eigen::MatrixXd json_to_matrix(const nlohmann::json& v) {
  if (v.is_number()) return Eigen::MatrixXd::Constant(1, 1, v.get<double>());
  if (!v[0].is_array()) return json_to_vector(v).transpose();  // one row, as MATLAB's [1 2 3]
  Eigen::MatrixXd out(static_cast<Eigen::Index>(v.size()), static_cast<Eigen::Index>(v[0].size()));
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t j = 0; j < v[i].size(); ++j)
      out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = v[i][j].get<double>();
  return out;
}

bool Params::has(const std::string& name) const { return values_.contains(name); }

const nlohmann::json& Params::at(const std::string& name) const {
  auto it = values_.find(name);
  // A parameter the diagram must give is checked against the schema before the block's code
  // runs (registry.cpp); one missing here is one the code reads but the schema does not declare,
  // or declares optional without a default while the code does not ask has() first.
  if (it == values_.end())
    throw ParamError(name,
                     "the block's code reads parameter '" + name +
                         "', which it was not given: its schema does not declare it, or declares it optional "
                         "without a default and the code reads it without asking has() (the block type's schema "
                         "and its code disagree)",
                     "param.missing");
  return *it;
}

namespace {
// A value read with another accessor than its schema type (a block whose code and schema
// disagree): a ParamError naming the parameter, not the JSON library's own message.
template <class F>
auto read_as(const nlohmann::json& v, const std::string& name, const char* as, F&& get) -> decltype(get(v)) {
  try {
    return get(v);
  } catch (const nlohmann::json::exception&) {
    throw ParamError(name,
                     "the block's code reads parameter '" + name + "' as " + as + ", but it is " + describe_json(v) +
                         " (the block type's schema and its code disagree)",
                     "param.type");
  }
}
}  // namespace

double Params::number(const std::string& name) const {
  return read_as(at(name), name, "a number", [](const nlohmann::json& v) { return v.get<double>(); });
}
int Params::integer(const std::string& name) const {
  const nlohmann::json& value = at(name);
  const double d = read_as(value, name, "an integer", [](const nlohmann::json& v) { return v.get<double>(); });
  // A schema of type Number read as an integer: a fraction or a value beyond int is the code's
  // mistake, not a value to truncate or overflow.
  if (!(d == std::trunc(d) && d >= std::numeric_limits<int>::min() && d <= std::numeric_limits<int>::max()))
    throw ParamError(name,
                     "the block's code reads parameter '" + name + "' as an integer, but it is " + describe_json(value) +
                         " (the block type's schema and its code disagree)",
                     "param.type");
  return static_cast<int>(d);
}
bool Params::boolean(const std::string& name) const {
  return read_as(at(name), name, "a boolean", [](const nlohmann::json& v) { return v.get<bool>(); });
}
std::string Params::string(const std::string& name) const {
  return read_as(at(name), name, "a string", [](const nlohmann::json& v) { return v.get<std::string>(); });
}
std::vector<std::string> Params::strings(const std::string& name) const {
  return read_as(at(name), name, "an array of strings", [](const nlohmann::json& v) { return v.get<std::vector<std::string>>(); });
}
Eigen::VectorXd Params::vector(const std::string& name) const {
  return read_as(at(name), name, "a vector of numbers", [](const nlohmann::json& v) { return json_to_vector(v); });
}
Eigen::MatrixXd Params::matrix(const std::string& name) const {
  return read_as(at(name), name, "a matrix of numbers", [](const nlohmann::json& v) { return json_to_matrix(v); });
}
const nlohmann::json& Params::json(const std::string& name) const { return at(name); }

}  // namespace blockflow
