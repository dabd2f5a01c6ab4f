// "Did you mean": the closest of a list of names to a mistyped one, for messages about unknown methods, node
// types, parameters, commands and options.
#pragma once
#include <string>
#include <vector>

namespace relief {

// The candidate nearest to `word` (edit distance, ignoring case), when it is near enough to be a typo
// (at most a third of the word's length, and at least 1); "" otherwise.
std::string closest(const std::string& word, const std::vector<std::string>& candidates);
// " (did you mean X?)" or "".
std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace relief
