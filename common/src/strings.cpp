#include "partita/common/strings.hpp"

#include <algorithm>
#include <sstream>

namespace partita {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  // Optimal string alignment: Levenshtein plus the transposition of two neighbours, the most
  // common typo ("tpc" for "tcp" is one edit, not two).
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[n][m];
}

std::string nearest_name(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_d = static_cast<std::size_t>(-1);
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    // Ties go to the candidate with the same first letter: people rarely mistype that one.
    const bool better = d < best_d || (d == best_d && !word.empty() && !c.empty() &&
                                       c[0] == word[0] && (best.empty() || best[0] != word[0]));
    if (better) {
      best_d = d;
      best = c;
    }
  }
  // A typo changes a few characters; beyond half the word it is a different word.
  const std::size_t limit = std::max<std::size_t>(2, word.size() / 2);
  return best_d <= limit ? best : std::string{};
}

std::string backticked(std::string_view name) { return "`" + std::string(name) + "`"; }

std::string format_seconds(double seconds) {
  std::ostringstream o;
  o << seconds;
  return o.str();
}

std::string join_quoted(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += ", ";
    out += "`" + items[i] + "`";
  }
  return out;
}

}  // namespace partita
