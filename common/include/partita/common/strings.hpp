#pragma once
#include <string>
#include <string_view>
#include <vector>

namespace partita {

// Edit distance (Levenshtein), for "did you mean" hints.
std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidate closest to `word`, or "" when none is plausibly a typo of it.
std::string nearest_name(std::string_view word, const std::vector<std::string>& candidates);

// `name` (backticks, as names appear in every message).
std::string backticked(std::string_view name);

// Seconds as a person reads them in a message: 2, 0.25, 1e-05 (shortest %g form).
std::string format_seconds(double seconds);

// "a, b, c" (each quoted with backticks).
std::string join_quoted(const std::vector<std::string>& items);

}  // namespace partita
