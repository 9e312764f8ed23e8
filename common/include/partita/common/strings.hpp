#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace partita {

// Edit distance (Levenshtein), for "did you mean" hints.
std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidate closest to `word`, or "" when none is plausibly a typo of it.
std::string nearest_name(std::string_view word, const std::vector<std::string>& candidates);

// "a, b, c" (each quoted with backticks).
std::string join_quoted(const std::vector<std::string>& items);

}  // namespace partita
