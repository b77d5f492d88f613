#include "blockflow/observer.h"

#include <algorithm>
#include <charconv>
#include <cmath>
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

void CsvObserver::on_start(const Diagram& diagram) {
  // The longest line a row can make, so that on_record never grows line_: every value at most
  // 24 characters in shortest round-trip form ("-2.2250738585072014e-308") and its comma.
  constexpr std::size_t kMaxNumberChars = 24;
  std::size_t widest = 0;
  for (const auto& r : diagram.recorders()) widest = std::max(widest, r.columns.size());
  line_.reserve((widest + 1) * (kMaxNumberChars + 1) + 1);
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw RunError("output.io", "cannot create the output folder " + dir_.string() + ": " + ec.message());
  for (const auto& r : diagram.recorders()) {
    File f;
    f.final_path = dir_ / (r.id + ".csv");
    f.temp_path = dir_ / (r.id + ".csv.tmp");
    f.fp = std::fopen(f.temp_path.c_str(), "wb");
    if (!f.fp) throw RunError("output.io", "cannot write " + f.temp_path.string());
    std::setvbuf(f.fp, nullptr, _IOFBF, 1 << 16);  // bounded buffer: memory stays flat however long the run
    std::string header = "t";
    for (const auto& c : r.columns) header += "," + c;
    header += "\n";
    std::fwrite(header.data(), 1, header.size(), f.fp);
    files_.push_back(std::move(f));
  }
}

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
  std::fwrite(line_.data(), 1, line_.size(), files_[recorder].fp);
}

void CsvObserver::commit() {
  for (auto& f : files_) {
    if (!f.fp) continue;
    const bool ok = std::fflush(f.fp) == 0 && !std::ferror(f.fp);
    std::fclose(f.fp);
    f.fp = nullptr;
    if (!ok) throw RunError("output.io", "writing " + f.temp_path.string() + " failed (disk full?)");
    std::error_code ec;
    std::filesystem::rename(f.temp_path, f.final_path, ec);
    if (ec) throw RunError("output.io", "cannot rename " + f.temp_path.string() + " to " + f.final_path.string() + ": " + ec.message());
  }
}

void CsvObserver::discard() {
  for (auto& f : files_) {
    if (f.fp) {
      std::fclose(f.fp);
      f.fp = nullptr;
      std::error_code ec;
      std::filesystem::remove(f.temp_path, ec);
    }
  }
}

std::vector<std::filesystem::path> CsvObserver::files() const {
  std::vector<std::filesystem::path> out;
  for (const auto& f : files_) out.push_back(f.final_path);
  return out;
}

}  // namespace blockflow
