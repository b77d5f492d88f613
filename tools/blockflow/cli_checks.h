#pragma once
// Checks of command-line values that need the text as given, before CLI11 converts it.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <string>

namespace blockflow::cli {

// --t-end: a value that reads as a number but not a finite one > 0 ("nan", "inf", "1e400", which
// converts to inf, "1e-400", which converts to 0, "-1") is refused with the text given; once
// converted it could only be printed as JSON's null or 0. Text that is not a number is left to
// CLI11's conversion error.
inline CLI::Validator finite_seconds() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        const char* begin = text.c_str();
        char* end = nullptr;
        const double v = std::strtod(begin, &end);
        if (end == begin || (std::isfinite(v) && v > 0)) return "";  // refused: nan, inf, and 1e-400 (it reads as 0)
        return "expected a finite number > 0 (s), got " + text;
      },
      "SECONDS");
}

}  // namespace blockflow::cli
