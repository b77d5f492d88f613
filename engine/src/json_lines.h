#pragma once
// Maps JSON pointers of a document's values to the line they start on, so that diagnostics
// about semantics (not only syntax errors) can name the line. nlohmann-json keeps no positions
// in a parsed value, so this scans the (already validated) text once.
#include <map>
#include <string>

namespace blockflow::detail {

class JsonLines {
 public:
  JsonLines() = default;
  // Records values down to `max_depth` levels (a pointer like /blocks/3/params/Ra is depth 4).
  JsonLines(const std::string& text, int max_depth);
  // Line of the value at `pointer`, or of its nearest recorded parent; 0 when unknown.
  int line(const std::string& pointer) const;

 private:
  std::map<std::string, int> lines_;
};

std::string escape_pointer_token(const std::string& token);

}  // namespace blockflow::detail
