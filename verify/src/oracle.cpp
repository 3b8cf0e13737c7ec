// FormatOracle; see oracle.h. Written from DESIGN.md's definition of a format alone.
#include "vapr/verify/oracle.h"

#include "vapr/core/host_device.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace vapr::verify {
namespace {

// The bit cast is the only piece shared with vapr::core (no conversion logic).
double fp32_value(uint32_t bits) { return core::detail::float_from_bits(bits); }

}  // namespace

FormatOracle::FormatOracle(const core::FpFormat& format) : format_(format) {
  if (format.rounding == core::Rounding::kStochastic)
    throw std::invalid_argument("FormatOracle: stochastic rounding has no single answer");
  if (format.is_fp32()) return;
  if (format.width() > 16) throw std::invalid_argument("FormatOracle: formats up to 16 bits");
  const uint32_t magnitudes = 1u << (format.exp_bits + format.man_bits);
  std::vector<std::pair<double, uint32_t>> table;
  for (uint32_t c = 0; c < magnitudes; ++c) {
    const double v = decode(c);
    if (std::isfinite(v)) table.emplace_back(v, c);
  }
  std::sort(table.begin(), table.end());
  for (const auto& [v, c] : table) {
    values_.push_back(v);
    codes_.push_back(c);
  }
  const size_t n = values_.size();
  // One step past the largest finite value, with the code that would follow it.
  values_.push_back(values_[n - 1] + (values_[n - 1] - values_[n - 2]));
  codes_.push_back(codes_[n - 1] + 1);
}

bool FormatOracle::is_nan_code(uint32_t code) const { return std::isnan(decode(code)); }

double FormatOracle::decode(uint32_t code) const {
  const int e_bits = format_.exp_bits;
  const int m_bits = format_.man_bits;
  const bool negative = (code >> (e_bits + m_bits)) & 1u;
  const uint32_t e = (code >> m_bits) & ((1u << e_bits) - 1);
  const uint32_t m = code & ((1u << m_bits) - 1);
  const uint32_t e_all_ones = (1u << e_bits) - 1;
  const uint32_t m_all_ones = (1u << m_bits) - 1;
  double value;
  if (format_.specials == core::Specials::kIeee && e == e_all_ones) {
    value = m == 0 ? std::numeric_limits<double>::infinity() : std::numeric_limits<double>::quiet_NaN();
  } else if (format_.specials == core::Specials::kNanOnly && e == e_all_ones && m == m_all_ones) {
    value = std::numeric_limits<double>::quiet_NaN();
  } else {
    const int bias = (1 << (e_bits - 1)) - 1;
    if (e == 0)
      value = std::ldexp(static_cast<double>(m), 1 - bias - m_bits);
    else
      value = std::ldexp(static_cast<double>((1u << m_bits) + m), static_cast<int>(e) - bias - m_bits);
  }
  return negative ? -value : value;
}

uint32_t FormatOracle::overflow_code() const {
  const bool to_special = format_.overflow == core::Overflow::kInfOrNan &&
                          format_.rounding == core::Rounding::kNearestEven &&
                          format_.specials != core::Specials::kFinite;
  const uint32_t max_code = codes_[codes_.size() - 2];
  if (!to_special) return max_code;
  const uint32_t e_all_ones = (1u << format_.exp_bits) - 1;
  if (format_.specials == core::Specials::kIeee) return e_all_ones << format_.man_bits;  // Inf
  return (1u << (format_.exp_bits + format_.man_bits)) - 1;                              // NaN
}

uint32_t FormatOracle::finish(uint32_t magnitude_code, bool negative) const {
  const bool subnormal = magnitude_code != 0 && (magnitude_code >> format_.man_bits) == 0;
  if (subnormal && format_.subnormals == core::Subnormals::kFlush) magnitude_code = 0;
  return magnitude_code | (negative ? 1u << (format_.exp_bits + format_.man_bits) : 0u);
}

uint32_t FormatOracle::choose(size_t below, double x) const {
  const size_t last = values_.size() - 1;  // the overflow sentinel
  if (below >= last) return overflow_code();
  if (x == values_[below] || format_.rounding == core::Rounding::kTowardZero) return codes_[below];
  const double mid = values_[below] + (values_[below + 1] - values_[below]) / 2;
  size_t pick;
  if (x < mid)
    pick = below;
  else if (x > mid)
    pick = below + 1;
  else
    pick = (codes_[below] % 2 == 0) ? below : below + 1;
  return pick == last ? overflow_code() : codes_[pick];
}

uint32_t FormatOracle::encode_nonfinite(uint32_t bits) const {
  const bool negative = bits >> 31;
  const uint32_t sign = negative ? 1u << (format_.exp_bits + format_.man_bits) : 0u;
  const uint32_t max_code = codes_[codes_.size() - 2];
  const uint32_t e_all_ones = (1u << format_.exp_bits) - 1;
  if ((bits & 0x7FFFFFu) != 0) {                                       // NaN
    if (format_.specials == core::Specials::kFinite) return max_code;  // +max
    if (format_.specials == core::Specials::kIeee)
      return sign | (e_all_ones << format_.man_bits) | (1u << (format_.man_bits - 1));
    return sign | ((1u << (format_.exp_bits + format_.man_bits)) - 1);
  }
  const bool keep_inf = format_.overflow == core::Overflow::kInfOrNan;
  if (keep_inf && format_.specials == core::Specials::kIeee) return sign | (e_all_ones << format_.man_bits);
  if (keep_inf && format_.specials == core::Specials::kNanOnly)
    return sign | ((1u << (format_.exp_bits + format_.man_bits)) - 1);
  return sign | max_code;
}

uint32_t FormatOracle::encode(uint32_t bits) const {
  if (format_.is_fp32()) return bits;
  if (((bits >> 23) & 0xFF) == 0xFF) return encode_nonfinite(bits);
  const double x = std::fabs(fp32_value(bits));
  const size_t below = static_cast<size_t>(std::upper_bound(values_.begin(), values_.end(), x) - values_.begin()) - 1;
  return finish(choose(below, x), bits >> 31);
}

uint32_t FormatOracle::encode_monotone(uint32_t bits, size_t& cursor) const {
  if (format_.is_fp32()) return bits;
  if (((bits >> 23) & 0xFF) == 0xFF) return encode_nonfinite(bits);
  const double x = std::fabs(fp32_value(bits));
  if (cursor >= values_.size() || values_[cursor] > x) cursor = 0;  // new sweep
  while (cursor + 1 < values_.size() && values_[cursor + 1] <= x) ++cursor;
  return finish(choose(cursor, x), bits >> 31);
}

uint32_t FormatOracle::encode_by_scan(uint32_t bits) const {
  if (format_.is_fp32()) return bits;
  if (((bits >> 23) & 0xFF) == 0xFF) return encode_nonfinite(bits);
  const double x = std::fabs(fp32_value(bits));
  // Plain scan over every code: the nearest value (or largest not above x for RTZ), lowest
  // distance wins, a tie goes to the even code; the overflow sentinel is one more candidate.
  size_t best = 0;
  for (size_t i = 0; i < values_.size(); ++i) {
    if (format_.rounding == core::Rounding::kTowardZero) {
      if (values_[i] <= x) best = i;
      continue;
    }
    const double d = std::fabs(values_[i] - x);
    const double best_d = std::fabs(values_[best] - x);
    if (d < best_d || (d == best_d && codes_[i] % 2 == 0)) best = i;
  }
  if (x >= values_.back()) best = values_.size() - 1;
  const uint32_t code = best == values_.size() - 1 ? overflow_code() : codes_[best];
  return finish(code, bits >> 31);
}

}  // namespace vapr::verify
