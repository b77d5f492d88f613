#pragma once
// Observers receive what recorders (scopes) see. Blocks do no I/O: the Simulator hands each
// recorder's input values to every observer at the recorder's hits.
#include <filesystem>
#include <fstream>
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

// Writes <dir>/<recorder id>.csv with the header "t,<columns>" and every value in the shortest
// form that reads back to the same double. Rows go to "<file>.tmp"; commit() renames them into
// place, discard() removes them, so a failed run never leaves a half-written file.
class CsvObserver : public Observer {
 public:
  explicit CsvObserver(std::filesystem::path dir);
  ~CsvObserver() override;
  void on_start(const Diagram& diagram) override;
  void on_record(int recorder, double t, std::span<const double> row) override;
  void commit();   // flush and rename every file into place; throws RunError on I/O failure
  void discard();  // remove the temporary files
  std::vector<std::filesystem::path> files() const;

 private:
  struct File {
    std::filesystem::path final_path, temp_path;
    std::FILE* fp = nullptr;
  };
  std::filesystem::path dir_;
  std::vector<File> files_;
  std::string line_;
};

// Shortest decimal text that parses back to exactly v ("0.1", "1e-300", "nan", "inf").
std::string format_double(double v);

}  // namespace blockflow
