// Checks of command-line values at the boundary, before any conversion can
// wrap or hide them: an integer option is digits (no sign where it must be
// >= 0, so "-1" can never become 2^64 - 1), a real option is a finite number,
// each in a stated range; the message names the value and the range in
// plain digits (CLI11's own Range prints DBL_MAX with 300 digits).
#pragma once

#include <CLI/CLI.hpp>
#include <limits>
#include <string>

namespace rodflow::jobrunner {

// An integer in [lo, hi].
CLI::Validator integer_in(long long lo, long long hi);
// A finite real in the interval from lo to hi; open ends excluded.
CLI::Validator real_in(double lo, double hi, bool lo_open = false, bool hi_open = false);
// Any finite real (the engine's validate() checks the physical range).
CLI::Validator finite_real();
// A non-empty text (a file or directory name).
CLI::Validator non_empty();

// Printable form of a message or value: control bytes and NULs as \xNN, so
// a binary file's text never cuts or scrambles a message.
std::string printable(const std::string& s);

// A number as messages and tables print it (printf format f, default
// "%.6g": plain digits, no trailing zeros).
std::string number_text(double v, const char* f = "%.6g");

constexpr long long kMaxSeed = std::numeric_limits<long long>::max();

}  // namespace rodflow::jobrunner
