#pragma once
// "Did you mean": the known name nearest to a misspelt one, for the loader's and the builder's
// messages (engine-internal).
#include <string>
#include <vector>

namespace blockflow::detail {

// The known name closest to word: the same name in another case ("Sine" for sine, "ra" for Ra),
// else the nearest within 2 edits — an inserted, deleted or changed letter, or two neighbours
// swapped ("unit_dealy") — within 1 edit for a word of 2 to 4 letters ("Tn" for Tm), and none
// for one letter (only the case). "" when none is, or the word is longer than 200 characters; ties go
// to the first in `known`.
std::string closest_name(const std::string& word, const std::vector<std::string>& known);

// "; did you mean 'x'?" for the closest name, or "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& known);
// The same as an aside, " (did you mean 'x'?)", for a message that goes on after it.
std::string did_you_mean_aside(const std::string& word, const std::vector<std::string>& known);

}  // namespace blockflow::detail
