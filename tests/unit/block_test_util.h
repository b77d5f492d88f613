#pragma once
// Shared by the block unit tests: a diagram file around a few blocks, and lookup of the
// diagnostic that points at one parameter.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/test_util.h"

namespace blockflow::testing {

inline constexpr const char* kDefaultSimulation = R"({"t_end": 1.0, "solver": "rk4", "max_step": 0.01})";

// A diagram in the file format; `blocks` and `connections` are JSON array texts.
inline std::string diagram(const std::string& blocks, const std::string& connections,
                           const std::string& simulation = kDefaultSimulation) {
  return R"({"blockflow": 1, "name": "unit", "simulation": )" + simulation + R"(, "blocks": )" + blocks +
         R"(, "connections": )" + connections + "}";
}

inline bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The first diagnostic whose pointer ends with `suffix` (e.g. "/params/upper"), or nullptr.
inline const Diagnostic* find_pointer(const std::vector<Diagnostic>& diags, const std::string& suffix) {
  for (const auto& d : diags)
    if (ends_with(d.pointer, suffix)) return &d;
  return nullptr;
}

// All diagnostics, one per line, for failure messages.
inline std::string describe(const std::vector<Diagnostic>& diags) {
  std::string s;
  for (const auto& d : diags) s += d.format() + "\n";
  return s;
}

// Asserts that the diagram is rejected with `id` at a pointer ending with `pointer_suffix` and
// returns that diagnostic's message ("" when it is missing, after a failed expectation).
inline std::string expect_rejected(const std::string& text, const std::string& id,
                                   const std::string& pointer_suffix) {
  const std::vector<Diagnostic> diags = rejection(text);
  const Diagnostic* d = find_pointer(diags, pointer_suffix);
  EXPECT_NE(d, nullptr) << "no diagnostic at ..." << pointer_suffix << "; got:\n" << describe(diags);
  if (!d) return "";
  EXPECT_EQ(d->id, id) << d->format();
  return d->message;
}

}  // namespace blockflow::testing
