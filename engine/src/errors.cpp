#include "blockflow/errors.h"

#include <cstdio>

#include <algorithm>

namespace blockflow {

std::string printable_text(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  auto escape = [&](unsigned char ch) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "\\x%02x", ch);
    out += buf;
  };
  for (std::size_t i = 0; i < text.size();) {
    const auto ch = static_cast<unsigned char>(text[i]);
    if (ch >= 0x20 && ch < 0x7f) {
      out += static_cast<char>(ch);
      ++i;
      continue;
    }
    // A whole, well-formed UTF-8 sequence (no overlongs, no surrogates) is kept as it is.
    const int n = ch >= 0xc2 && ch <= 0xdf ? 2 : ch >= 0xe0 && ch <= 0xef ? 3 : ch >= 0xf0 && ch <= 0xf4 ? 4 : 0;
    bool ok = n > 0 && i + n <= text.size();
    for (int k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(text[i + k]) & 0xc0) == 0x80;
    if (ok && n == 3) {
      const auto c1 = static_cast<unsigned char>(text[i + 1]);
      ok = !(ch == 0xe0 && c1 < 0xa0) && !(ch == 0xed && c1 >= 0xa0);
    }
    if (ok && n == 4) {
      const auto c1 = static_cast<unsigned char>(text[i + 1]);
      ok = !(ch == 0xf0 && c1 < 0x90) && !(ch == 0xf4 && c1 >= 0x90);
    }
    if (ok) {
      out.append(text.substr(i, n));
      i += n;
    } else {
      escape(ch);
      ++i;
    }
  }
  return out;
}

std::string Diagnostic::format() const {
  std::string s = "error[" + id + "] ";
  s += pointer.empty() ? std::string("(diagram)") : printable_text(pointer);
  s += ": " + printable_text(message);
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
