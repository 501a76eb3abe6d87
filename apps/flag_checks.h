#pragma once
// Checks of numeric flags at the edge, with messages a person reads: CLI11's own number
// validators state their bounds as 300-digit doubles, and its conversion of a 64-bit unsigned
// flag saturates ("99999999999999999999999" became 2^64 - 1) or wraps ("-1") without a word.
#include <CLI/CLI.hpp>

namespace seil::app {

// A 64-bit seed: a decimal integer from 0 to 18446744073709551615; anything else is an error.
CLI::Validator seed_value();
// An integer flag of at least `lo`: "must be at least 1, got -5".
CLI::Validator at_least(long long lo);

}  // namespace seil::app
