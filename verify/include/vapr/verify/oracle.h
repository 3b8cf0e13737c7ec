// FormatOracle: an encoder that shares no code with vapr::core's converter.
//
// It enumerates every code of a format, decodes each one exactly into a double with its own
// formula (std::ldexp), sorts the finite values and rounds an input by searching that table:
// nearest value, ties to the even code, or the largest value not above the input for
// round-toward-zero. Overflow follows IEEE 754-2019 7.4 with the format's rule: the value one
// step past the largest finite number (its code is the largest finite code + 1) stands for
// "overflow" in the search, so the tie rule decides the overflow threshold exactly as it
// decides any other tie. Formats up to 16 bits wide are enumerated; FP32 is the identity.
#pragma once

#include <cstdint>
#include <vector>

#include "vapr/core/fp_format.h"

namespace vapr::verify {

class FormatOracle {
 public:
  /// Throws std::invalid_argument for stochastic rounding (checked elsewhere) or a format
  /// wider than 16 bits other than FP32.
  explicit FormatOracle(const core::FpFormat& format);

  const core::FpFormat& format() const { return format_; }

  /// The exact value of a code; NaN for NaN codes, +-Inf for Inf codes.
  double decode(uint32_t code) const;
  bool is_nan_code(uint32_t code) const;

  /// The code FP32 input `bits` must encode to (found by bisection).
  uint32_t encode(uint32_t fp32_bits) const;

  /// Same result, for inputs visited with non-decreasing magnitude: `cursor` carries the table
  /// position between calls (start at 0); each call costs O(1) amortised.
  uint32_t encode_monotone(uint32_t fp32_bits, size_t& cursor) const;

  /// Number of finite non-negative table entries (for tests).
  size_t table_size() const { return values_.size() - 1; }
  /// Brute force: scan every finite value, no sorting or bisection; for checking the oracle.
  uint32_t encode_by_scan(uint32_t fp32_bits) const;

 private:
  uint32_t choose(size_t below, double magnitude) const;  // values_[below] <= magnitude
  uint32_t finish(uint32_t magnitude_code, bool negative) const;
  uint32_t encode_nonfinite(uint32_t fp32_bits) const;
  uint32_t overflow_code() const;

  core::FpFormat format_;
  std::vector<double> values_;   // ascending finite magnitudes, then the overflow sentinel
  std::vector<uint32_t> codes_;  // magnitude code of each entry
};

}  // namespace vapr::verify
