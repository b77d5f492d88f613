#include "blockflow/errors.h"

#include <algorithm>

namespace blockflow {

std::string Diagnostic::format() const {
  std::string s = "error[" + id + "] ";
  s += pointer.empty() ? std::string("(diagram)") : pointer;
  s += ": " + message;
  if (line > 0) s += " (line " + std::to_string(line) + ")";
  return s;
}

namespace {
std::string join(const std::vector<Diagnostic>& d) {
  std::string s;
  for (const auto& x : d) {
    if (!s.empty()) s += '\n';
    s += x.format();
  }
  return s;
}
}  // namespace

DiagramError::DiagramError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(join(diagnostics)), diagnostics_(std::move(diagnostics)) {}

DiagramError::DiagramError(std::string id, std::string pointer, std::string message)
    : DiagramError(std::vector<Diagnostic>{{std::move(id), std::move(pointer), std::move(message), 0}}) {}

bool DiagramError::has(const std::string& id) const {
  return std::any_of(diagnostics_.begin(), diagnostics_.end(), [&](const Diagnostic& d) { return d.id == id; });
}

}  // namespace blockflow
