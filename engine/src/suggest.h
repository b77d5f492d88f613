#pragma once
// "Did you mean": the known name nearest to a misspelt one, for the loader's and the builder's
// messages (engine-internal).
#include <string>
#include <vector>

namespace blockflow::detail {

// The known name closest to word: the same name in another case ("Sine" for sine, "ra" for Ra),
// else the nearest within 2 edits — an inserted, deleted or changed letter, or two neighbours
// swapped ("unit_dealy") — or within 1 edit for a word of up to 3 letters. "" when none is; ties go
// to the first in `known`.
std::string closest_name(const std::string& word, const std::vector<std::string>& known);

// "; did you mean 'x'?" for the closest name, or "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& known);

}  // namespace blockflow::detail
