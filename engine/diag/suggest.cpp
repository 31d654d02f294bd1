#include "engine/diag/suggest.hpp"

#include <algorithm>
#include <cctype>

namespace occ {

int editDistance(std::string_view a, std::string_view b) {
  // Optimal string alignment (Levenshtein plus adjacent transpositions): "titel" is one edit from
  // "title", the commonest typo of all.
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1));
  auto same = [&](size_t i, size_t j) {
    return std::tolower((unsigned char)a[i]) == std::tolower((unsigned char)b[j]);
  };
  for (size_t i = 0; i <= n; ++i) d[i][0] = int(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = int(j);
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j) {
      d[i][j] = std::min(
          {d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (same(i - 1, j - 1) ? 0 : 1)});
      if (i > 1 && j > 1 && same(i - 1, j - 2) && same(i - 2, j - 1))
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

std::string nearestWord(std::string_view word, const std::vector<std::string>& candidates) {
  // A third of the length keeps "positon" -> "position" but not "id" -> "map".
  const int limit = std::max(1, int(word.size()) / 3);
  std::string best;
  int bestD = limit + 1;
  for (const auto& c : candidates) {
    // The distance is at least the difference in length: skipping those keeps the answer and
    // keeps a 10 MB key from costing a 10M-row table per candidate.
    const size_t gap = word.size() > c.size() ? word.size() - c.size() : c.size() - word.size();
    if (gap >= size_t(bestD)) continue;
    const int d = editDistance(word, c);
    if (d < bestD) {
      bestD = d;
      best = c;
    }
  }
  return best;
}

std::string didYouMean(std::string_view word, const std::vector<std::string>& candidates) {
  const std::string near = nearestWord(word, candidates);
  return near.empty() ? std::string() : " (did you mean '" + near + "'?)";
}

}  // namespace occ
