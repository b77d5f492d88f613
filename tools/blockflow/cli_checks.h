#pragma once
// Checks of command-line values that need the text as given, before CLI11 converts it.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <string>

namespace blockflow::cli {

// --t-end: a decimal number, finite and > 0, written as the whole value ("5", "0.25", "2e3").
// Refused with the text given: "", "abc", "5 " or " 5", "0x10" (strtod would read hexadecimal),
// "nan", "inf", "1e400" (it converts to inf), "1e-400" (to 0), "-1"; once converted a value
// could only be printed as JSON's null or 0.
inline CLI::Validator finite_seconds() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const bool decimal = !text.empty() && text.find_first_not_of("0123456789.eE+-") == std::string::npos;
        char* end = nullptr;
        const double v = decimal ? std::strtod(text.c_str(), &end) : 0.0;
        if (decimal && end == text.c_str() + text.size() && std::isfinite(v) && v > 0) return "";
        return "expected a finite number > 0 (s), got " + (text.empty() ? std::string("''") : text);
      },
      "SECONDS");
}

// A folder or file argument that must not be empty: "" would silently mean the default.
inline CLI::Validator non_empty(const char* what) {
  return CLI::Validator(
      [what](std::string& text) -> std::string { return text.empty() ? std::string("expected ") + what + ", got ''" : ""; },
      "");
}

}  // namespace blockflow::cli
