#include "suggest.h"

#include <algorithm>
#include <cctype>

namespace blockflow::detail {

namespace {
constexpr std::size_t kLongest = 200;  // longer words are not names anyone misspelt

// Edit distance with adjacent transpositions (optimal string alignment), in three rolling rows.
std::size_t distance(const std::string& a, const std::string& b) {
  const std::size_t m = b.size();
  std::vector<std::size_t> two(m + 1), one(m + 1), cur(m + 1);
  for (std::size_t j = 0; j <= m; ++j) one[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= m; ++j) {
      cur[j] = std::min({one[j] + 1, cur[j - 1] + 1, one[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) cur[j] = std::min(cur[j], two[j - 2] + 1);
    }
    std::swap(two, one);
    std::swap(one, cur);
  }
  return one[m];
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

std::string closest_name(const std::string& word, const std::vector<std::string>& known) {
  if (word.empty() || word.size() > kLongest) return "";
  const std::string w = lower(word);
  for (const auto& k : known)
    if (k != word && k.size() == word.size() && lower(k) == w) return k;
  // Edits allowed: none for one letter (only another case), 1 for two to four, else 2.
  const std::size_t limit = word.size() <= 1 ? 0 : word.size() <= 4 ? 1 : 2;
  if (limit == 0) return "";
  std::string best;
  std::size_t best_d = limit + 1;
  for (const auto& k : known) {
    if (k == word || k.size() > word.size() + limit || k.size() + limit < word.size()) continue;
    const std::size_t d = distance(w, lower(k));
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  if (!best.empty() || word.size() < 4) return best;
  // An abbreviation or a cut-off name ("transfer_fcn", "integ"): the one name that shares the
  // longest start with the word, at least 4 letters and 60 % of the shorter of the two.
  std::size_t best_p = 0;
  bool tie = false;
  for (const auto& k : known) {
    std::size_t p = 0;
    while (p < w.size() && p < k.size() && w[p] == std::tolower(static_cast<unsigned char>(k[p]))) ++p;
    if (p < 4 || 5 * p < 3 * std::min(w.size(), k.size())) continue;
    if (p > best_p) {
      best_p = p;
      best = k;
      tie = false;
    } else if (p == best_p) {
      tie = true;
    }
  }
  return tie ? "" : best;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& known) {
  const std::string c = closest_name(word, known);
  return c.empty() ? "" : "; did you mean '" + c + "'?";
}

std::string did_you_mean_aside(const std::string& word, const std::vector<std::string>& known) {
  const std::string c = closest_name(word, known);
  return c.empty() ? "" : " (did you mean '" + c + "'?)";
}

}  // namespace blockflow::detail
