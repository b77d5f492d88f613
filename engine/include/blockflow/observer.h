#pragma once
// Observers receive what recorders (scopes) see. Blocks do no I/O: the Simulator hands each
// recorder's input values to every observer at the recorder's hits.
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "blockflow/diagram.h"

namespace blockflow {

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_start(const Diagram& diagram) { (void)diagram; }
  // `recorder` indexes diagram.recorders(); row holds one value per column.
  virtual void on_record(int recorder, double t, std::span<const double> row) = 0;
};

// Keeps every row in memory; for tests and for callers that post-process.
class MemoryRecorder : public Observer {
 public:
  struct Trace {
    std::string id;
    std::vector<std::string> columns;
    std::vector<double> t;
    std::vector<std::vector<double>> rows;
    // Values of one column over time; throws std::out_of_range for an unknown column.
    std::vector<double> column(const std::string& name) const;
  };
  void on_start(const Diagram& diagram) override;
  void on_record(int recorder, double t, std::span<const double> row) override;
  const Trace& trace(const std::string& recorder_id) const;  // throws std::out_of_range
  const std::vector<Trace>& traces() const { return traces_; }

 private:
  std::vector<Trace> traces_;
};

// A file written as "<path>.<pid>.tmp" (always a new file of this process: never a file, FIFO or
// link that was there) and renamed onto <path> only when it is complete, so that a failure never
// leaves a half-written file where a complete one was. open() refuses a folder
// standing at <path> (it would refuse the rename only at the end) and throws
// RunError("output.io") with the OS's reason; write() remembers the first failure; finish()
// flushes and closes, returning that failure's errno (0: the file is complete); rename() puts
// it into place (RunError on failure). The temporary file never outlives discard(), a failed
// rename() or the object.
class PendingFile {
 public:
  explicit PendingFile(std::filesystem::path path);
  ~PendingFile() { discard(); }
  PendingFile(PendingFile&& other) noexcept;
  PendingFile& operator=(PendingFile&&) = delete;
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;

  void open(std::size_t buffer_bytes = 0);  // 0: the C library's buffer
  void write(const char* data, std::size_t n) {
    if (std::fwrite(data, 1, n, fp_) != n && error_ == 0) error_ = errno ? errno : EIO;
  }
  int finish();
  void rename();
  void discard();
  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& temp_path() const { return temp_; }
  // The process number in `file_name` when it is the name of a temporary file a PendingFile
  // makes for a file named `name` ("<name>.<pid>.tmp" or "<name>.<pid>-<n>.tmp"), else 0.
  static long temp_owner(const std::string& file_name, const std::string& name);
  int error() const { return error_; }  // errno of the first write that failed, else 0

 private:
  std::filesystem::path path_, temp_;
  std::FILE* fp_ = nullptr;
  bool temp_exists_ = false;  // temp_ was created and is not renamed or removed yet
  int error_ = 0;             // errno of the first write that failed
};

// The OS's text for an errno value ("No space left on device").
std::string os_reason(int err);

// Writes <dir>/<recorder id>.csv with the header "t,<columns>" and every value in the shortest
// form that reads back to the same double. Rows go to "<file>.<pid>.tmp"; commit() renames them
// into place, discard() removes them, so a failed run never leaves a half-written file.
//
// open() creates the folder and every temporary file before time starts; when any of that
// fails it removes what it made and throws RunError("output.io") with the OS's reason, so a
// run whose outputs cannot all be written replaces nothing on disk. A caller may call open()
// itself before the run (blockflow run does, so that nothing is simulated for nothing);
// on_start() opens the files unless open() already did. No ".tmp" file outlives a failure of
// open(), commit() or discard(), nor the observer.
class CsvObserver : public Observer {
 public:
  explicit CsvObserver(std::filesystem::path dir);
  ~CsvObserver() override;
  CsvObserver(const CsvObserver&) = delete;
  CsvObserver& operator=(const CsvObserver&) = delete;
  void open(const Diagram& diagram);  // throws RunError("output.io")
  void on_start(const Diagram& diagram) override;
  void on_record(int recorder, double t, std::span<const double> row) override;
  // Flushes every file, then renames every one into place. When a file cannot be written out
  // (a full disk) no file is renamed: the files already on disk are kept as they were. Every
  // temporary file left is removed before it throws RunError("output.io"). `before_renaming`,
  // when given, runs once every file is complete, just before the first rename.
  void commit(const std::function<void()>& before_renaming = {});
  void discard();  // remove the temporary files
  bool is_open() const { return open_; }
  std::vector<std::filesystem::path> files() const;

 private:
  void remove_temps();
  std::filesystem::path dir_;
  std::vector<PendingFile> files_;  // one per recorder
  std::string line_;
  bool open_ = false;
};

// Shortest decimal text that parses back to exactly v ("0.1", "1e-300", "nan", "inf").
std::string format_double(double v);

}  // namespace blockflow
