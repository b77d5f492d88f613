#include "blockflow/regression.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "json_lines.h"

namespace blockflow {

namespace {

using nlohmann::json;

std::string short_num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// At most 20 names, each shown printable and at most 40 characters long: a golden's header may
// be anything (two million columns, escape sequences), and a message is read by a person.
std::string list(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size() && i < 20; ++i)
    s += (s.empty() ? "" : ", ") + printable_text(v[i].size() > 40 ? v[i].substr(0, 40) + "..." : v[i]);
  if (v.size() > 20) s += ", ... (" + std::to_string(v.size()) + " columns)";
  return s;
}

// Adds a test.config diagnostic with the line of `pointer` in the file, as every other
// diagram error has.
class ConfigProblems {
 public:
  explicit ConfigProblems(const DiagramSpec& spec) : spec_(spec) {}
  void add(const std::string& pointer, std::string message) {
    diags_.add("test.config", pointer, std::move(message), spec_.line_of ? spec_.line_of(pointer) : 0);
  }
  void throw_if_any() const { diags_.throw_if_any(); }

 private:
  const DiagramSpec& spec_;
  Diagnostics diags_;
};

std::string token(const std::string& key) { return "/" + detail::escape_pointer_token(key); }

void read_tolerance(const json& obj, const std::string& ptr, Tolerance& tol, ConfigProblems& diags, bool allow_other_keys) {
  for (const auto& [key, value] : obj.items()) {
    double* target = key == "atol" ? &tol.atol : key == "rtol" ? &tol.rtol : key == "time_tol" ? &tol.time_tol : nullptr;
    if (!target) {
      if (!allow_other_keys) diags.add(ptr + token(key), "unknown key \"" + key + "\"; expected atol, rtol, time_tol");
      continue;
    }
    if (!value.is_number() || !std::isfinite(value.get<double>()) || value.get<double>() < 0)
      diags.add(ptr + token(key), "expected a number >= 0, got " + value.dump());
    else
      *target = value.get<double>();
  }
}

// "1st", "2nd", "3rd", "4th", ..., "11th", "12th", "13th", "21st".
std::string ordinal(long long k) {
  const long long tens = k % 100, units = k % 10;
  const char* suffix = tens >= 11 && tens <= 13 ? "th" : units == 1 ? "st" : units == 2 ? "nd" : units == 3 ? "rd" : "th";
  return std::to_string(k) + suffix;
}

// k >= 2 when `sparse` is `dense` thinned to every k-th row, starting with its first (what
// "every": k keeps), the times equal up to round-off; 0 otherwise.
long long thinned_by(const std::vector<double>& dense, const std::vector<double>& sparse) {
  const auto same = [](double a, double b) { return std::fabs(a - b) <= 1e-12 * std::max(1.0, std::fabs(a)); };
  if (sparse.size() < 2 || dense.size() <= sparse.size() || !same(dense[0], sparse[0])) return 0;
  std::size_t k = 1;
  while (k < dense.size() && dense[k] < sparse[1] && !same(dense[k], sparse[1])) ++k;
  if (k < 2 || k >= dense.size() || !same(dense[k], sparse[1])) return 0;
  if (sparse.size() != (dense.size() + k - 1) / k) return 0;
  for (std::size_t j = 0; j < sparse.size(); ++j)
    if (!same(dense[j * k], sparse[j])) return 0;
  return static_cast<long long>(k);
}

}  // namespace

const Tolerance& TestConfig::tolerance_for(const std::string& signal) const {
  auto it = signals.find(signal);
  return it == signals.end() ? tolerance : it->second;
}

TestConfig read_test_config(const DiagramSpec& spec) {
  ConfigProblems diags(spec);
  TestConfig c;
  const std::filesystem::path folder = spec.source.empty() ? std::filesystem::path(".") : spec.source.parent_path();
  const std::string stem = spec.source.empty() ? spec.name : spec.source.stem().string();
  c.golden_dir = folder / "expected" / stem;
  const json& doc = spec.document;
  if (doc.contains("test")) {
    const json& t = doc["test"];
    if (!t.is_object()) {
      diags.add("/test", "expected an object {\"atol\", \"rtol\", \"time_tol\", \"every\", \"golden\", \"signals\"}");
    } else {
      read_tolerance(t, "/test", c.tolerance, diags, true);
      for (const auto& [key, value] : t.items()) {
        const std::string ptr = "/test" + token(key);
        if (key == "atol" || key == "rtol" || key == "time_tol") continue;
        if (key == "golden") {
          if (!value.is_string() || value.get<std::string>().empty())
            diags.add(ptr, "expected a folder (relative to the diagram's folder), got " + value.dump());
          else
            c.golden_dir = folder / value.get<std::string>();
        } else if (key == "every") {
          if (!value.is_number_integer() || value.get<long long>() < 1)
            diags.add(ptr, "expected an integer >= 1 (keep every N-th row), got " + value.dump());
          else
            c.every = value.get<long long>();
        } else if (key == "signals") {
          if (!value.is_object()) {
            diags.add(ptr, "expected an object {\"<scope>.<column>\": {\"atol\": ...}}");
            continue;
          }
          for (const auto& [sig, tol] : value.items()) {
            if (!tol.is_object()) {
              diags.add(ptr + token(sig), "expected an object {\"atol\", \"rtol\", \"time_tol\"}");
              continue;
            }
            Tolerance x = c.tolerance;
            read_tolerance(tol, ptr + token(sig), x, diags, false);
            c.signals[sig] = x;
          }
        } else {
          diags.add(ptr, "unknown key \"" + key + "\"; expected golden, atol, rtol, time_tol, every, signals");
        }
      }
    }
  }
  if (doc.contains("expect")) {
    const json& e = doc["expect"];
    if (!e.is_object()) {
      diags.add("/expect", "expected an object {\"metrics.<block id>\": {\"min\": ..., \"max\": ...}}");
    } else {
      for (const auto& [key, value] : e.items()) {
        const std::string ptr = "/expect" + token(key);
        TestConfig::Expectation x;
        x.key = key;
        if (key.rfind("metrics.", 0) != 0) {
          diags.add(ptr, "expected a key \"metrics.<block id>\", got \"" + key + "\"");
          continue;
        }
        if (!value.is_object()) {
          diags.add(ptr, "expected {\"min\": number, \"max\": number}");
          continue;
        }
        for (const auto& [bound, v] : value.items()) {
          if (bound != "min" && bound != "max") {
            diags.add(ptr + token(bound), "unknown key \"" + bound + "\"; expected min, max");
            continue;
          }
          if (!v.is_number()) {
            diags.add(ptr + token(bound), "expected a number, got " + v.dump());
            continue;
          }
          (bound == "min" ? x.min : x.max) = v.get<double>();
        }
        if (!x.min && !x.max) diags.add(ptr, "give \"min\", \"max\" or both");
        if (x.min && x.max && *x.min > *x.max)  // no value could pass: a mistake, not a test
          diags.add(ptr, "min " + json(*x.min).dump() + " is above max " + json(*x.max).dump() + "; expected min <= max");
        c.expectations.push_back(x);
      }
    }
  }
  diags.throw_if_any();
  return c;
}

Table read_csv_table(const std::filesystem::path& path) {
  // A FIFO or a device would block the reader or never end.
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error("cannot read " + path.string() + ": it is not a regular file");
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  Table t;
  std::string line;
  long long n = 0;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::string cur;
    for (char ch : s) {
      if (ch == ',') {
        out.push_back(cur);
        cur.clear();
      } else {
        cur += ch;
      }
    }
    out.push_back(cur);
    return out;
  };
  // A cell as a message shows it: printable (a NUL, an escape sequence, bytes that are not
  // UTF-8 escaped) and at most 40 characters of it.
  const auto shown = [](const std::string& c) {
    const std::string p = printable_text(c.size() > 40 ? c.substr(0, 40) : c);
    return "\"" + p + (c.size() > 40 ? "\" (" + std::to_string(c.size()) + " characters)" : "\"");
  };
  // A line's end is "\n" or "\r\n"; a "\r" anywhere else is part of a cell (and no number).
  const auto next_line = [&](std::string& l) {
    if (!std::getline(in, l)) return false;
    if (!l.empty() && l.back() == '\r') l.pop_back();
    return true;
  };
  if (!next_line(line)) throw std::runtime_error(path.string() + ": empty file");
  ++n;
  if (line.rfind("\xEF\xBB\xBF", 0) == 0)
    throw std::runtime_error(path.string() + ":1: the file starts with a byte order mark (EF BB BF); a golden is plain "
                                             "UTF-8 text whose header starts with \"t\"");
  auto header = split(line);
  if (header.empty() || header[0] != "t")
    throw std::runtime_error(path.string() + ":1: the header must start with \"t\", got " + shown(header.empty() ? "" : header[0]));
  t.columns.assign(header.begin() + 1, header.end());
  while (next_line(line)) {
    ++n;
    if (line.empty()) continue;
    auto cells = split(line);
    if (cells.size() != header.size())
      throw std::runtime_error(path.string() + ":" + std::to_string(n) + ": expected " + std::to_string(header.size()) +
                               " values, got " + std::to_string(cells.size()));
    std::vector<double> row(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::string& c = cells[i];
      auto r = std::from_chars(c.data(), c.data() + c.size(), row[i]);
      const std::string where = path.string() + ":" + std::to_string(n) + ": column " + std::to_string(i + 1) + " (" +
                                printable_text(header[i].substr(0, 40)) + ")";
      if (r.ec != std::errc() || r.ptr != c.data() + c.size())
        throw std::runtime_error(where + ": " + shown(c) + " is not a number");
      if (!std::isfinite(row[i]))  // a run stops at a NaN or an infinity: it never records one
        throw std::runtime_error(where + ": " + shown(c) + " is not a finite number; a run never records one");
    }
    t.t.push_back(row[0]);
    t.rows.emplace_back(row.begin() + 1, row.end());
  }
  return t;
}

void write_csv_table(const std::filesystem::path& path, const Table& table) { stage_csv_table(path, table)->rename(); }

std::unique_ptr<PendingFile> stage_csv_table(const std::filesystem::path& path, const Table& table) {
  std::error_code made;
  std::filesystem::create_directories(path.parent_path(), made);
  if (made)
    throw std::runtime_error("cannot create the folder " + path.parent_path().string() + " for " +
                             path.filename().string() + ": " + made.message() +
                             (made == std::errc::not_a_directory || made == std::errc::file_exists
                                  ? " (a file stands where a folder on the way is needed)"
                                  : ""));
  // Through a new temporary file of this process and a rename (observer.h), as a run's CSVs.
  auto staged = std::make_unique<PendingFile>(path);
  PendingFile& file = *staged;
  file.open(1 << 16);  // throws RunError (a std::runtime_error) naming the file
  std::string line = "t";
  for (const auto& c : table.columns) line += "," + c;
  line += "\n";
  file.write(line.data(), line.size());
  for (std::size_t i = 0; i < table.t.size(); ++i) {
    line = format_double(table.t[i]);
    for (double v : table.rows[i]) line += "," + format_double(v);
    line += "\n";
    file.write(line.data(), line.size());
  }
  if (const int err = file.finish()) {
    file.discard();
    throw std::runtime_error("cannot write " + file.temp_path().string() + ": " + os_reason(err));
  }
  return staged;
}

Table table_from_trace(const MemoryRecorder::Trace& trace, long long every) {
  Table t;
  t.columns = trace.columns;
  for (std::size_t i = 0; i < trace.t.size(); i += static_cast<std::size_t>(every)) {
    t.t.push_back(trace.t[i]);
    t.rows.push_back(trace.rows[i]);
  }
  return t;
}

bool ScopeReport::ok() const {
  if (!problems.empty()) return false;
  return std::all_of(signals.begin(), signals.end(), [](const SignalReport& s) { return s.ok(); });
}

ScopeReport compare_tables(const std::string& scope, const Table& expected, const Table& actual, const TestConfig& config) {
  ScopeReport r;
  r.scope = scope;
  if (expected.columns != actual.columns)
    r.problems.push_back("columns differ: expected [" + list(expected.columns) + "], got [" + list(actual.columns) + "]");
  // The rows compared, as (expected row, actual row): those at the same time. A sample is only
  // ever compared with the sample of the same time; rows whose times differ are reported as a
  // structural difference, not as a cascade of wrong values.
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  std::size_t searched = 0;  // actual rows [0, searched) are the ones time_tol may look at
  const std::size_t n = std::min(expected.t.size(), actual.t.size());
  std::size_t aligned = 0;
  for (; aligned < n; ++aligned) {
    const double slack = std::max(config.tolerance.time_tol, 1e-12 * std::max(1.0, std::fabs(expected.t[aligned])));
    if (std::fabs(expected.t[aligned] - actual.t[aligned]) > slack) break;
  }
  long long k = 0;
  bool run_thinner = false;  // this run keeps every k-th row of the goldens (else the reverse)
  if (aligned < n || expected.t.size() != actual.t.size()) {
    if ((k = thinned_by(expected.t, actual.t)) != 0) run_thinner = true;
    else k = thinned_by(actual.t, expected.t);
  }
  if (k != 0) {
    const std::size_t step = static_cast<std::size_t>(k);
    const std::size_t rows = std::min(expected.t.size(), actual.t.size());
    for (std::size_t j = 0; j < rows; ++j) pairs.emplace_back(run_thinner ? j * step : j, run_thinner ? j : j * step);
    searched = actual.t.size();
    r.thinned = k;
    const std::string K = std::to_string(k), now = " (now " + std::to_string(config.every) + ")";
    std::string p = "the goldens are thinned differently: ";
    if (run_thinner)
      p += "this run keeps every " + ordinal(k) + " of their " + std::to_string(expected.t.size()) + " rows (" +
           std::to_string(actual.t.size()) + " rows), as if they were recorded with " +
           (config.every % k == 0 ? "\"every\": " + std::to_string(config.every / k) + now + " or a " + K +
                                        " times shorter scope period or solver step"
                                  : "a " + K + " times shorter scope period or solver step (or another \"every\")");
    else
      p += "they keep every " + ordinal(k) + " of this run's " + std::to_string(actual.t.size()) + " rows (" +
           std::to_string(expected.t.size()) + " rows), as if they were recorded with \"every\": " +
           std::to_string(config.every * k) + now + " or a " + K + " times longer scope period or solver step";
    p += "; the " + std::to_string(rows) + " rows at the same times are compared";
    r.problems.push_back(p);
  } else {
    for (std::size_t i = 0; i < aligned; ++i) pairs.emplace_back(i, i);
    searched = aligned;
    if (expected.t.size() != actual.t.size())
      r.problems.push_back("expected " + std::to_string(expected.t.size()) + " rows, got " + std::to_string(actual.t.size()) +
                           (aligned ? " (the first " + std::to_string(aligned) + " are compared)" : ""));
    if (aligned < n)
      r.problems.push_back("the time of row " + std::to_string(aligned + 1) + " differs: expected t = " +
                           format_double(expected.t[aligned]) + ", got " + format_double(actual.t[aligned]) +
                           " (a changed period, offset or t_end?); the rows from it on are not compared");
  }
  for (std::size_t ce = 0; ce < expected.columns.size(); ++ce) {
    const std::string& name = expected.columns[ce];
    auto it = std::find(actual.columns.begin(), actual.columns.end(), name);
    if (it == actual.columns.end()) continue;
    const std::size_t ca = static_cast<std::size_t>(it - actual.columns.begin());
    SignalReport s;
    s.signal = scope + "." + name;
    s.tolerance = config.tolerance_for(s.signal);
    const Tolerance& tol = s.tolerance;
    for (const auto& [ie, i] : pairs) {
      const double e = expected.rows[ie][ce];
      const double a = actual.rows[i][ca];
      auto error_of = [&](double x) {
        if (std::isnan(e) && std::isnan(x)) return 0.0;
        if (std::isnan(e) || std::isnan(x)) return std::numeric_limits<double>::infinity();
        if (std::isinf(e) || std::isinf(x)) return e == x ? 0.0 : std::numeric_limits<double>::infinity();
        return std::fabs(x - e);
      };
      double err = error_of(a);
      const double bound = tol.atol + tol.rtol * (std::isfinite(e) ? std::fabs(e) : 0.0);
      if (err > bound && tol.time_tol > 0) {
        // An event may shift by up to time_tol: accept a nearby sample that matches. The slack
        // lets time_tol = one period reach the next sample although 1.01 - 1.0 > 0.01 in doubles.
        const double reach = tol.time_tol * (1.0 + 1e-9) + 1e-12 * std::max(1.0, std::fabs(actual.t[i]));
        for (std::size_t j = i; j-- > 0 && actual.t[i] - actual.t[j] <= reach;) err = std::min(err, error_of(actual.rows[j][ca]));
        for (std::size_t j = i + 1; j < searched && actual.t[j] - actual.t[i] <= reach; ++j)
          err = std::min(err, error_of(actual.rows[j][ca]));
      }
      ++s.samples;
      if (err > bound) {
        if (s.failures == 0) {
          s.first_t = expected.t[ie];
          s.first_expected = e;
          s.first_actual = a;
        }
        ++s.failures;
      }
      if (err > s.worst_error) {
        s.worst_error = err;
        s.worst_t = expected.t[ie];
        s.worst_expected = e;
        s.worst_actual = a;
      }
    }
    r.signals.push_back(s);
  }
  return r;
}

std::string describe(const SignalReport& s) {
  std::ostringstream os;
  os << s.signal << ": " << s.failures << " of " << s.samples << " samples outside |actual - expected| <= "
     << short_num(s.tolerance.atol) << " + " << short_num(s.tolerance.rtol) << " |expected|";
  if (s.tolerance.time_tol > 0) os << " (time_tol " << short_num(s.tolerance.time_tol) << " s)";
  os << "; first at t = " << format_double(s.first_t) << " (expected " << format_double(s.first_expected) << ", actual "
     << format_double(s.first_actual) << "); largest error " << short_num(s.worst_error) << " at t = "
     << format_double(s.worst_t) << " (expected " << format_double(s.worst_expected) << ", actual "
     << format_double(s.worst_actual) << ")";
  return os.str();
}

std::string describe(const ScopeReport& r) {
  std::string s;
  for (const auto& p : r.problems) s += "  " + r.scope + ": " + p + "\n";
  for (const auto& sig : r.signals)
    if (!sig.ok()) s += "  " + describe(sig) + "\n";
  return s;
}

}  // namespace blockflow
