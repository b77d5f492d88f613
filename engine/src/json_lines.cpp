#include "json_lines.h"

#include <set>
#include <vector>

#include <nlohmann/json.hpp>

namespace blockflow::detail {

std::string escape_pointer_token(const std::string& token) {
  std::string out;
  for (char c : token) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

JsonLines::JsonLines(const std::string& text, int max_depth) {
  struct Frame {
    bool object;
    std::string key;
    long index = 0;
    bool expect_key;
    std::set<std::string> keys;
  };
  std::vector<Frame> stack;
  int line = 1;
  auto pointer = [&]() {
    std::string p;
    for (const auto& f : stack) p += "/" + (f.object ? escape_pointer_token(f.key) : std::to_string(f.index));
    return p;
  };
  auto record = [&]() {
    const int depth = static_cast<int>(stack.size());
    if (depth <= max_depth || (depth <= max_depth + kMemberDepth && stack.back().object)) lines_.emplace(pointer(), line);
  };
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n; ++i) {
    const char c = text[i];
    if (c == '\n') { ++line; continue; }
    if (c == ' ' || c == '\t' || c == '\r') continue;
    if (c == '"') {
      const std::size_t begin = i;
      bool escaped = false;
      std::string s;
      for (++i; i < n && text[i] != '"'; ++i) {
        if (text[i] == '\\' && i + 1 < n) {
          ++i;
          escaped = true;
        }
        if (text[i] == '\n') ++line;
        s += text[i];
      }
      // A key written with escapes ("\u0062lockflow") is the key it decodes to, for the
      // duplicate check and the pointers; a bad escape is left to the parser to report.
      if (escaped && i < n) {
        const auto decoded = nlohmann::json::parse(text.begin() + static_cast<std::ptrdiff_t>(begin),
                                                   text.begin() + static_cast<std::ptrdiff_t>(i) + 1, nullptr, false);
        if (decoded.is_string()) s = decoded.get<std::string>();
      }
      if (!stack.empty() && stack.back().object && stack.back().expect_key) {
        if (!stack.back().keys.insert(s).second) {
          stack.back().key = s;
          duplicates_.push_back({pointer(), line});
        }
        stack.back().key = std::move(s);
      } else {
        record();
      }
      continue;
    }
    if (c == ':') { if (!stack.empty()) stack.back().expect_key = false; continue; }
    if (c == ',') {
      if (!stack.empty()) {
        if (stack.back().object) stack.back().expect_key = true;
        else ++stack.back().index;
      }
      continue;
    }
    if (c == '{' || c == '[') {
      record();
      stack.push_back({c == '{', "", 0, c == '{', {}});
      if (static_cast<int>(stack.size()) > depth_) {
        depth_ = static_cast<int>(stack.size());
        depth_line_ = line;
      }
      continue;
    }
    if (c == '}' || c == ']') {
      if (!stack.empty()) stack.pop_back();
      continue;
    }
    record();  // number or literal
    while (i + 1 < n && text[i + 1] != ',' && text[i + 1] != '}' && text[i + 1] != ']' && text[i + 1] != '\n' &&
           text[i + 1] != ' ')
      ++i;
  }
}

int JsonLines::line(const std::string& pointer) const {
  std::string p = pointer;
  while (true) {
    auto it = lines_.find(p);
    if (it != lines_.end()) return it->second;
    if (p.empty()) return 0;
    auto slash = p.rfind('/');
    p = slash == std::string::npos ? std::string() : p.substr(0, slash);
  }
}

}  // namespace blockflow::detail
