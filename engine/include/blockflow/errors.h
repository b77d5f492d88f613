#pragma once
// Diagnostics and the two exception types a user of the engine sees.
//
// Every problem found before time starts is a Diagnostic: a stable id (for tests and for
// people searching the docs), the JSON pointer of the offending entry, and a one-line message
// that says what is wrong and what was expected. The loader and the builder collect all of them
// and throw one DiagramError; the CLI prints them as
//     error[<id>] <pointer>: <message>
// and exits with code 2. A failure during the run (a NaN in a signal, a solver that cannot
// meet its tolerance) is a RunError and exit code 3.
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace blockflow {

// The text with every byte that is not printable ASCII or part of well-formed UTF-8 written as
// \xNN: messages may quote a file's bytes, and a terminal or a log must not get them raw.
std::string printable_text(std::string_view text);

struct Diagnostic {
  std::string id;       // e.g. "connect.width"
  std::string pointer;  // JSON pointer, e.g. "/connections/3"; empty when not tied to the file
  std::string message;  // what is wrong; what was expected
  int line = 0;         // 1-based line in the diagram file, 0 when unknown

  // "error[id] pointer: message (line N)", with bytes that are not printable text escaped
  std::string format() const;
};

class DiagramError : public std::runtime_error {
 public:
  explicit DiagramError(std::vector<Diagnostic> diagnostics);
  DiagramError(std::string id, std::string pointer, std::string message);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  bool has(const std::string& id) const;

 private:
  std::vector<Diagnostic> diagnostics_;
};

// Thrown from inside a block's factory or width hook for a problem with one parameter; the
// registry turns it into a Diagnostic pointing at /blocks/<i>/params/<param>.
class ParamError : public std::runtime_error {
 public:
  ParamError(std::string param, const std::string& message, std::string id = "param.value")
      : std::runtime_error(message), param_(std::move(param)), id_(std::move(id)) {}
  const std::string& param() const { return param_; }
  const std::string& id() const { return id_; }

 private:
  std::string param_;
  std::string id_;
};

// Thrown by a block at build time for a problem that is not one parameter's (for instance
// incompatible input widths); reported at /blocks/<i> with the block id.
class BlockError : public std::runtime_error {
 public:
  explicit BlockError(const std::string& message, std::string id = "block.invalid")
      : std::runtime_error(message), id_(std::move(id)) {}
  const std::string& id() const { return id_; }

 private:
  std::string id_;
};

// A failure while time runs. Exit code 3.
class RunError : public std::runtime_error {
 public:
  RunError(std::string id, const std::string& message)
      : std::runtime_error(message), id_(std::move(id)) {}
  const std::string& id() const { return id_; }
  std::string format() const { return "error[" + id_ + "] " + printable_text(what()); }

 private:
  std::string id_;
};

// Collects diagnostics; throws them all at once.
class Diagnostics {
 public:
  void add(std::string id, std::string pointer, std::string message, int line = 0) {
    list_.push_back({std::move(id), std::move(pointer), std::move(message), line});
  }
  void add(Diagnostic d) { list_.push_back(std::move(d)); }
  void append(const std::vector<Diagnostic>& more) { list_.insert(list_.end(), more.begin(), more.end()); }
  bool empty() const { return list_.empty(); }
  std::size_t size() const { return list_.size(); }
  const std::vector<Diagnostic>& list() const { return list_; }
  // Starts the messages added since the first `from` with `prefix`, unless they contain `unless`.
  void prefix_since(std::size_t from, const std::string& prefix, const std::string& unless) {
    for (std::size_t i = from; i < list_.size(); ++i)
      if (list_[i].message.find(unless) == std::string::npos) list_[i].message = prefix + list_[i].message;
  }
  void throw_if_any() const {
    if (!list_.empty()) throw DiagramError(list_);
  }

 private:
  std::vector<Diagnostic> list_;
};

}  // namespace blockflow
