// The one "did you mean" of the project: the same typo gets the same suggestion in a tour, a
// scene, a playback script and on the command line.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace occ {

// Edit distance (Levenshtein with adjacent transpositions, case-insensitive) between two strings.
int editDistance(std::string_view a, std::string_view b);

// The candidate nearest to `word` when it is plausibly a typo of it (distance at most 1 for
// short words, at most a third of the length otherwise); empty when none is close.
std::string nearestWord(std::string_view word, const std::vector<std::string>& candidates);

// " (did you mean 'x'?)" with nearestWord's answer, or "" when there is none: appended to a
// message about an unknown name.
std::string didYouMean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace occ
