#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

namespace sp::app {

// Number checks for options whose messages name the bound and the value given
// ("--pace: must be a number >= 0, got -1"), where CLI11's own checks print the largest double.
extern const CLI::Validator kNonNegative;  // a finite number >= 0
extern const CLI::Validator kPositive;     // a finite number > 0

// The options that several commands share (acquire and bench), each with its one help text:
// add them through these, so that the commands cannot drift apart.
CLI::Option* AddToleranceOption(CLI::App* cmd, double* tolerance);
CLI::Option* AddChannelsOption(CLI::App* cmd, int* channels);
CLI::Option* AddMaxPatternsOption(CLI::App* cmd, int64_t* max_patterns);
CLI::Option* AddThreadsOption(CLI::App* cmd, int* threads);
CLI::Option* AddNoiseRelativeOption(CLI::App* cmd, double* relative);
CLI::Option* AddNoiseSeedOption(CLI::App* cmd, uint64_t* seed);

// The option of `command` (or, without one, of `app`) nearest to the unknown `word`
// ("--tolernace" -> "--tolerance"), or "" when none is close: at most a third of its letters
// differ (edits, with a swap of two neighbours counting once), or `word` is a prefix of exactly
// one option.
std::string NearestOption(const CLI::App& command, const std::string& word);

// For an error of unexpected arguments in `argv`: a line "did you mean --X?" for each unknown
// option that has a near one in its subcommand, or "" when there is none.
std::string SuggestOptions(const CLI::App& app, int argc, char** argv);

}  // namespace sp::app
