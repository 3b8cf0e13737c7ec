#include "vapr/core/number.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <system_error>

#include "vapr/core/error.h"

namespace vapr {
namespace {

// %.17g keeps every double exact in messages; integers print without an exponent.
std::string show(double v) { return fmt::format("{}", v); }

}  // namespace

int64_t parse_whole(std::string_view what, std::string_view text, int64_t lo, int64_t hi) {
  const auto fail = [&] {
    return ConfigError(fmt::format("{} {}: expected a whole number in [{}, {}]", what, text, lo, hi));
  };
  std::string_view digits = text;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  int64_t v = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v, 10);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size()) throw fail();
  if (v < lo || v > hi) throw fail();
  return v;
}

double parse_finite(std::string_view what, std::string_view text, double lo, double hi) {
  const auto fail = [&] {
    return ConfigError(fmt::format("{} {}: expected a finite number in [{}, {}]", what, text, show(lo), show(hi)));
  };
  std::string_view digits = text;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double v = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() || !std::isfinite(v)) throw fail();
  if (v < lo || v > hi) throw fail();
  return v;
}

double check_finite(std::string_view what, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi)
    throw ConfigError(fmt::format("{}: {} is not a finite number in [{}, {}]", what, show(value), show(lo), show(hi)));
  return value;
}

int64_t check_whole(std::string_view what, double value, int64_t lo, int64_t hi) {
  if (!std::isfinite(value) || value != std::floor(value) || value < static_cast<double>(lo) ||
      value > static_cast<double>(hi))
    throw ConfigError(fmt::format("{}: {} is not a whole number in [{}, {}]", what, show(value), lo, hi));
  return static_cast<int64_t>(value);
}

}  // namespace vapr
