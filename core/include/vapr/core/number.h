// The one reader of numbers that come from users: command-line options and the fields of
// every file vapr reads. Each check names the option or field, the text or value found and the
// range expected, so that a whole class of bad input (NaN, Inf, 1e300, -5 for a count, a
// count cut to 32 bits, "1.5" for a whole number, octal-looking text) is one ConfigError.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace vapr {

/// A decimal whole number in [lo, hi] ("12", "-3"; no sign for unsigned targets, no
/// fraction, no exponent, no leading or trailing text; leading zeros read as decimal).
/// Throws ConfigError("<what> <text>: expected a whole number in [lo, hi]").
int64_t parse_whole(std::string_view what, std::string_view text, int64_t lo, int64_t hi);

/// The same, as an int (the range must lie within int).
inline int parse_int(std::string_view what, std::string_view text, int lo, int hi) {
  return static_cast<int>(parse_whole(what, text, lo, hi));
}

/// A finite decimal number in [lo, hi] ("0.5", "-1e-3"; "nan", "inf", "1e99999" and trailing
/// text are rejected). Throws ConfigError("<what> <text>: expected a finite number in [lo, hi]").
double parse_finite(std::string_view what, std::string_view text, double lo, double hi);

/// Checks a number already read from a file (JSON, YAML): finite and in [lo, hi]; returns it.
/// Throws ConfigError("<what>: <value> is not a finite number in [lo, hi]").
double check_finite(std::string_view what, double value, double lo, double hi);

/// Checks that a number read from a file is a whole number in [lo, hi]; returns it.
int64_t check_whole(std::string_view what, double value, int64_t lo, int64_t hi);

/// The largest thread count a command accepts: more threads than this gain nothing and
/// would only exhaust memory or the process limit.
inline constexpr int kMaxThreads = 1024;

}  // namespace vapr
