#include "suggest.h"

#include <algorithm>
#include <cctype>

namespace blockflow::detail {

namespace {
// Edit distance with adjacent transpositions (optimal string alignment).
std::size_t distance(const std::string& a, const std::string& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i)
    for (std::size_t j = 1; j <= m; ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
}  // namespace

std::string closest_name(const std::string& word, const std::vector<std::string>& known) {
  if (word.empty() || word.size() > 200) return "";  // nothing to compare, or not a name
  const std::string w = lower(word);
  for (const auto& k : known)
    if (k != word && lower(k) == w) return k;
  const std::size_t limit = word.size() <= 3 ? 1 : 2;
  std::string best;
  std::size_t best_d = limit + 1;
  for (const auto& k : known) {
    if (k == word) continue;
    const std::size_t d = distance(w, lower(k));
    if (d < best_d) {
      best_d = d;
      best = k;
    }
  }
  return best;
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& known) {
  const std::string c = closest_name(word, known);
  return c.empty() ? "" : "; did you mean '" + c + "'?";
}

}  // namespace blockflow::detail
