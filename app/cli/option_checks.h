#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace sp::app {

// Number checks for options whose messages name the bound and the value given
// ("--pace: must be a number >= 0, got -1"), where CLI11's own checks print the largest double.
extern const CLI::Validator kNonNegative;  // a finite number >= 0
extern const CLI::Validator kPositive;     // a finite number > 0

// The option of `command` (or, without one, of `app`) nearest to the unknown `word`
// ("--tolernace" -> "--tolerance"), or "" when none is close: at most a third of its letters
// differ (edits, with a swap of two neighbours counting once), or `word` is a prefix of exactly
// one option.
std::string NearestOption(const CLI::App& command, const std::string& word);

// For an error of unexpected arguments in `argv`: a line "did you mean --X?" for each unknown
// option that has a near one in its subcommand, or "" when there is none.
std::string SuggestOptions(const CLI::App& app, int argc, char** argv);

}  // namespace sp::app
