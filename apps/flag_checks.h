#pragma once
// Checks of numeric flags at the edge, with messages a person reads: CLI11's own number
// validators state their bounds as 300-digit doubles, its conversion of a 64-bit unsigned
// flag saturates ("99999999999999999999999" became 2^64 - 1) or wraps ("-1") without a word,
// and an int that overflows is "Could not convert".
#include <CLI/CLI.hpp>
#include <climits>

namespace seil::app {

// A 64-bit seed: a decimal integer from 0 to 18446744073709551615; anything else is an error.
CLI::Validator seed_value();
// An int flag from `lo` to `hi`: "must be at least 1, got -5", "must be from 16 to 2048, got
// 4096", "expected an integer from 1 to 2147483647, got 1e3".
CLI::Validator int_in(int lo, int hi = INT_MAX);
inline CLI::Validator at_least(int lo) { return int_in(lo); }

}  // namespace seil::app
