#pragma once
// Maps JSON pointers of a document's values to the line they start on, so that diagnostics
// about semantics (not only syntax errors) can name the line. nlohmann-json keeps no positions
// in a parsed value, so this scans the (already validated) text once.
#include <map>
#include <string>
#include <vector>

namespace blockflow::detail {

class JsonLines {
 public:
  JsonLines() = default;
  // Records values down to `max_depth` levels (a pointer like /blocks/3/params/Ra is depth 4),
  // and members of objects kMemberDepth levels further (/blocks/3/params/plots/0/to): the
  // elements of deeper arrays (a matrix's numbers, as many as the file is long) are not.
  JsonLines(const std::string& text, int max_depth);
  static constexpr int kMemberDepth = 3;
  // Line of the value at `pointer`, or of its nearest recorded parent; 0 when unknown.
  int line(const std::string& pointer) const;
  // The deepest nesting of arrays and objects, and the line where it was first reached.
  int depth() const { return depth_; }
  int depth_line() const { return depth_line_; }
  // Keys that appear twice in one object (JSON allows it; nlohmann-json keeps the last).
  struct Duplicate {
    std::string pointer;
    int line;
  };
  const std::vector<Duplicate>& duplicates() const { return duplicates_; }

 private:
  std::map<std::string, int> lines_;
  int depth_ = 0, depth_line_ = 0;
  std::vector<Duplicate> duplicates_;
};

std::string escape_pointer_token(const std::string& token);

}  // namespace blockflow::detail
