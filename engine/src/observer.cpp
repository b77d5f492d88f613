#include "blockflow/observer.h"

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <system_error>
#include <stdexcept>

#include "blockflow/errors.h"

namespace blockflow {

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest round-trip form
  return std::string(buf, r.ptr);
}

std::vector<double> MemoryRecorder::Trace::column(const std::string& name) const {
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (columns[c] != name) continue;
    std::vector<double> out;
    out.reserve(rows.size());
    for (const auto& r : rows) out.push_back(r[c]);
    return out;
  }
  std::string known;
  for (const auto& c : columns) known += (known.empty() ? "" : ", ") + c;
  throw std::out_of_range("recorder '" + id + "' has no column '" + name + "'; columns: " + known);
}

void MemoryRecorder::on_start(const Diagram& diagram) {
  traces_.clear();
  for (const auto& r : diagram.recorders()) traces_.push_back({r.id, r.columns, {}, {}});
}

void MemoryRecorder::on_record(int recorder, double t, std::span<const double> row) {
  Trace& tr = traces_[recorder];
  tr.t.push_back(t);
  tr.rows.emplace_back(row.begin(), row.end());
}

const MemoryRecorder::Trace& MemoryRecorder::trace(const std::string& id) const {
  for (const auto& t : traces_)
    if (t.id == id) return t;
  throw std::out_of_range("no recorder '" + id + "'");
}

CsvObserver::CsvObserver(std::filesystem::path dir) : dir_(std::move(dir)) {}

CsvObserver::~CsvObserver() { discard(); }

namespace {

std::string os_reason(int err) { return std::error_code(err, std::generic_category()).message(); }

// Why `dir` cannot be made, when it is because it or a folder above it is a file: "ENOTDIR"
// alone does not say which.
std::string folder_problem(const std::filesystem::path& dir, const std::error_code& ec) {
  namespace fs = std::filesystem;
  std::error_code e;
  for (fs::path p = dir; !p.empty(); p = p.parent_path()) {
    const auto st = fs::status(p, e);
    if (fs::exists(st)) {
      if (!fs::is_directory(st)) return p == dir ? "it is a file, not a folder" : p.string() + " is a file, not a folder";
      break;
    }
    if (p == p.parent_path()) break;
  }
  return ec.message();
}

}  // namespace

void CsvObserver::open(const Diagram& diagram) {
  if (open_) return;
  // The longest line a row can make, so that on_record never grows line_: every value at most
  // 24 characters in shortest round-trip form ("-2.2250738585072014e-308") and its comma.
  constexpr std::size_t kMaxNumberChars = 24;
  std::size_t widest = 0;
  for (const auto& r : diagram.recorders()) widest = std::max(widest, r.columns.size());
  line_.reserve((widest + 1) * (kMaxNumberChars + 1) + 1);
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (!ec && !fs::is_directory(dir_, ec)) ec = std::make_error_code(std::errc::not_a_directory);
  if (ec) throw RunError("output.io", "cannot create the output folder " + dir_.string() + ": " + folder_problem(dir_, ec));
  // Every file is opened before any row is written: when one cannot be, the temporary files
  // made so far are removed and nothing on disk has changed.
  try {
    files_.clear();
    files_.reserve(diagram.recorders().size());
    for (const auto& r : diagram.recorders()) {
      File f;
      f.final_path = dir_ / (r.id + ".csv");
      f.temp_path = dir_ / (r.id + ".csv.tmp");
      // A folder in the file's place would refuse the rename only after the whole run.
      if (fs::is_directory(fs::symlink_status(f.final_path, ec)))
        throw RunError("output.io", "cannot write " + f.final_path.string() + ": it is a folder");
      f.fp = std::fopen(f.temp_path.c_str(), "wb");
      if (!f.fp) throw RunError("output.io", "cannot write " + f.temp_path.string() + ": " + os_reason(errno));
      f.temp_exists = true;
      files_.push_back(std::move(f));
      File& g = files_.back();
      std::setvbuf(g.fp, nullptr, _IOFBF, 1 << 16);  // bounded buffer: memory stays flat however long the run
      std::string header = "t";
      for (const auto& c : r.columns) header += "," + c;
      header += "\n";
      errno = 0;
      if (std::fwrite(header.data(), 1, header.size(), g.fp) != header.size()) g.error = errno ? errno : EIO;
    }
  } catch (...) {
    remove_temps();
    files_.clear();
    throw;
  }
  open_ = true;
}

void CsvObserver::on_start(const Diagram& diagram) { open(diagram); }

void CsvObserver::on_record(int recorder, double t, std::span<const double> row) {
  // Appends within the capacity reserved in on_start: no allocation while time runs.
  line_.clear();
  char buf[32];
  auto put = [&](double v) {
    if (std::isfinite(v)) {
      auto r = std::to_chars(buf, buf + sizeof buf, v);
      line_.append(buf, r.ptr);
    } else {
      line_ += std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
    }
  };
  put(t);
  for (double v : row) {
    line_ += ',';
    put(v);
  }
  line_ += '\n';
  File& f = files_[recorder];
  if (std::fwrite(line_.data(), 1, line_.size(), f.fp) != line_.size() && f.error == 0) f.error = errno ? errno : EIO;
}

void CsvObserver::commit(const std::function<void()>& before_renaming) {
  // First every file is written out and closed; only when all of them are complete is any renamed
  // into place, so a full disk leaves the previous run's files as they were.
  std::string failure;
  for (auto& f : files_) {
    if (!f.fp) continue;
    errno = 0;
    if (std::fflush(f.fp) != 0 && f.error == 0) f.error = errno ? errno : EIO;
    if (std::ferror(f.fp) && f.error == 0) f.error = EIO;
    errno = 0;
    if (std::fclose(f.fp) != 0 && f.error == 0) f.error = errno ? errno : EIO;
    f.fp = nullptr;
    if (f.error && failure.empty())
      failure = "writing " + f.temp_path.string() + " failed: " + os_reason(f.error) + "; no CSV file in " + dir_.string() +
                " was replaced";
  }
  if (!failure.empty()) {
    remove_temps();
    throw RunError("output.io", failure);
  }
  if (before_renaming) before_renaming();
  for (auto& f : files_) {
    if (!f.temp_exists) continue;
    std::error_code ec;
    std::filesystem::rename(f.temp_path, f.final_path, ec);
    if (ec) {
      const std::string why = "cannot rename " + f.temp_path.string() + " to " + f.final_path.string() + ": " + ec.message();
      remove_temps();  // this one and those not renamed yet
      throw RunError("output.io", why);
    }
    f.temp_exists = false;
  }
}

void CsvObserver::discard() { remove_temps(); }

void CsvObserver::remove_temps() {
  for (auto& f : files_) {
    if (f.fp) {
      std::fclose(f.fp);
      f.fp = nullptr;
    }
    if (f.temp_exists) {
      std::error_code ec;
      std::filesystem::remove(f.temp_path, ec);
      f.temp_exists = false;
    }
  }
}

std::vector<std::filesystem::path> CsvObserver::files() const {
  std::vector<std::filesystem::path> out;
  for (const auto& f : files_) out.push_back(f.final_path);
  return out;
}

}  // namespace blockflow
