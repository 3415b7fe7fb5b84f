// Checks for flag values, run by CLI11 on the flag's text before it is converted, so that no value
// wraps around, saturates or turns into nan silently. Each message says what is allowed.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

namespace pendubench {

// A finite number >= lo (> lo when `open`) and <= hi.
CLI::Validator FiniteNumber(double lo, bool open, double hi);
// An integer in [lo, hi], written in decimal digits (no sign for lo >= 0).
CLI::Validator IntegerIn(int64_t lo, int64_t hi);
// A seed: an integer in [0, 2^64 - 1].
CLI::Validator SeedText();

}  // namespace pendubench
