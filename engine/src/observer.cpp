#include "blockflow/observer.h"

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fcntl.h>
#include <unistd.h>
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

std::string os_reason(int err) { return std::error_code(err, std::generic_category()).message(); }

PendingFile::PendingFile(std::filesystem::path path) : path_(std::move(path)), temp_(path_.string() + ".tmp") {}

namespace {
// Creates a new temporary file beside `path` for writing: "<path>.<pid>.tmp" (or
// "<path>.<pid>-<n>.tmp" when that exists). It is made with O_EXCL and O_NOFOLLOW, so it is
// always a new regular file of this process: never a file, FIFO or symbolic link that was there
// before (a link would send the rows elsewhere, a FIFO would block), nor another run's
// temporary file when two runs write one folder.
std::FILE* create_temp(const std::filesystem::path& path, std::filesystem::path& temp) {
  const std::string stem = path.string() + "." + std::to_string(static_cast<long>(::getpid()));
  for (int n = 0; n < 100; ++n) {
    temp = stem + (n == 0 ? "" : "-" + std::to_string(n)) + ".tmp";
    const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) {
      std::FILE* fp = ::fdopen(fd, "wb");
      if (!fp) {
        const int err = errno;
        ::close(fd);
        ::unlink(temp.c_str());
        errno = err;
      }
      return fp;
    }
    if (errno != EEXIST) return nullptr;
  }
  errno = EEXIST;
  return nullptr;
}
}  // namespace

long PendingFile::temp_owner(const std::string& f, const std::string& name) {
  if (f.size() <= name.size() + 5 || f.compare(0, name.size() + 1, name + ".") != 0 ||
      f.compare(f.size() - 4, 4, ".tmp") != 0)
    return 0;
  const std::string mid = f.substr(name.size() + 1, f.size() - name.size() - 5);  // "<pid>" or "<pid>-<n>"
  const std::size_t dash = mid.find('-');
  const std::string pid = mid.substr(0, dash), n = dash == std::string::npos ? "1" : mid.substr(dash + 1);
  const auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 9 && s.find_first_not_of("0123456789") == std::string::npos;
  };
  return digits(pid) && digits(n) && pid[0] != '0' ? std::stol(pid) : 0;
}

PendingFile::PendingFile(PendingFile&& other) noexcept
    : path_(std::move(other.path_)), temp_(std::move(other.temp_)), fp_(other.fp_), temp_exists_(other.temp_exists_),
      error_(other.error_) {
  other.fp_ = nullptr;
  other.temp_exists_ = false;
}

void PendingFile::open(std::size_t buffer_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(std::filesystem::symlink_status(path_, ec)))
    throw RunError("output.io", "cannot write " + path_.string() + ": it is a folder");
  fp_ = create_temp(path_, temp_);
  if (!fp_) throw RunError("output.io", "cannot write " + temp_.string() + ": " + os_reason(errno));
  temp_exists_ = true;
  if (buffer_bytes > 0) std::setvbuf(fp_, nullptr, _IOFBF, buffer_bytes);
}

int PendingFile::finish() {
  if (!fp_) return error_;
  errno = 0;
  if (std::fflush(fp_) != 0 && error_ == 0) error_ = errno ? errno : EIO;
  if (std::ferror(fp_) && error_ == 0) error_ = EIO;
  errno = 0;
  if (std::fclose(fp_) != 0 && error_ == 0) error_ = errno ? errno : EIO;
  fp_ = nullptr;
  return error_;
}

void PendingFile::rename() {
  if (!temp_exists_) return;
  std::error_code ec;
  std::filesystem::rename(temp_, path_, ec);
  if (ec) {
    const std::string why = "cannot rename " + temp_.string() + " to " + path_.string() + ": " + ec.message();
    discard();
    throw RunError("output.io", why);
  }
  temp_exists_ = false;
}

void PendingFile::discard() {
  if (fp_) {
    std::fclose(fp_);
    fp_ = nullptr;
  }
  if (temp_exists_) {
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
    temp_exists_ = false;
  }
}

namespace {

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
      files_.emplace_back(dir_ / (r.id + ".csv"));
      files_.back().open(1 << 16);  // bounded buffer: memory stays flat however long the run
      std::string header = "t";
      for (const auto& c : r.columns) header += "," + c;
      header += "\n";
      files_.back().write(header.data(), header.size());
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
  PendingFile& f = files_[recorder];
  f.write(line_.data(), line_.size());
  // A full disk stops the run at once (the C library reports the failure when its buffer is
  // written out), rather than simulating on to the end for rows that cannot be kept.
  if (f.error() != 0)
    throw RunError("output.io", "writing " + f.temp_path().string() + " failed: " + os_reason(f.error()) +
                                    "; the run stops here and no CSV file in " + dir_.string() + " is replaced");
}

void CsvObserver::commit(const std::function<void()>& before_renaming) {
  // First every file is written out and closed; only when all of them are complete is any renamed
  // into place, so a full disk leaves the previous run's files as they were.
  std::string failure;
  for (auto& f : files_)
    if (const int err = f.finish(); err && failure.empty())
      failure = "writing " + f.temp_path().string() + " failed: " + os_reason(err) + "; no CSV file in " + dir_.string() +
                " was replaced";
  if (!failure.empty()) {
    remove_temps();
    throw RunError("output.io", failure);
  }
  if (before_renaming) before_renaming();
  try {
    for (auto& f : files_) f.rename();
  } catch (...) {
    remove_temps();  // those not renamed yet
    throw;
  }
}

void CsvObserver::discard() { remove_temps(); }

void CsvObserver::remove_temps() {
  for (auto& f : files_) f.discard();
}

std::vector<std::filesystem::path> CsvObserver::files() const {
  std::vector<std::filesystem::path> out;
  for (const auto& f : files_) out.push_back(f.path());
  return out;
}

}  // namespace blockflow
