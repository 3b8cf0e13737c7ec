// E8M0: the shared scale of the OCP microscaling (MX) formats, an unsigned power of two.
//
// OCP Microscaling Formats (MX) v1.0, section 5.4.1: 8 exponent bits, no sign bit, no
// mantissa, bias 127. Code c in 0..254 is exactly 2^(c - 127), so the range is 2^-127 .. 2^127;
// code 0xFF is NaN; there is no zero and no infinity.
//
// E8M0 is deliberately not an FpFormat. That grammar (fp_format.h) is signed, and in it an
// exponent field of 0 means zero or a subnormal, whereas E8M0's code 0 is the normal value
// 2^-127 (one binade below FP32's smallest normal, so it decodes to the FP32 subnormal
// 0x00400000). The block formats (block_format.h) compute E8M0 codes straight from an integer
// exponent; fp32_to_e8m0() is the general conversion, for tools and the reference checks.
//
// Rules of fp32_to_e8m0 (the specification defines the format, not conversions into it):
// * NaN, zero (either sign) and negative inputs give NaN: E8M0 represents none of them.
//   ml_dtypes' float8_e8m0fnu does the same; CUDA's __nv_cvt_float_to_e8m0 instead takes |x|
//   and maps zero to 2^-127 (a documented difference, checked only on positive inputs).
// * Rounding of a positive value x = t * 2^k, 1 <= t < 2: kTowardZero gives 2^k (CUDA's
//   cudaRoundZero; floor(log2 x), the exponent OCP's scale rule uses), kUp gives 2^(k+1) unless
//   t == 1 (cudaRoundPosInf), kNearestUp gives 2^(k+1) iff t >= 1.5, ties up (as ml_dtypes'
//   astype; with no mantissa bits there is no even mantissa to tie to).
// * Below 2^-127 the result is 2^-127 (code 0), as both references do: there is no zero.
// * Above 2^127 after rounding, and +Inf: NaN, or 2^127 (code 0xFE) with `saturate`, as CUDA's
//   __NV_NOSAT / __NV_SATFINITE.
#pragma once

#include <cstdint>

#include "vapr/core/host_device.h"

namespace vapr::core {

inline constexpr uint32_t kE8M0Nan = 0xFFu;
inline constexpr int kE8M0Bias = 127;
inline constexpr int kE8M0MinExponent = -127;  ///< code 0
inline constexpr int kE8M0MaxExponent = 127;   ///< code 0xFE

/// How fp32_to_e8m0 picks a power of two (see the file comment).
enum class E8M0Rounding : uint8_t { kTowardZero, kUp, kNearestUp };

VAPR_HD constexpr bool e8m0_is_nan(uint32_t code) { return (code & 0xFFu) == kE8M0Nan; }

/// The code of 2^e, with e clamped to [-127, 127] (the clamp of OCP MX v1.0 section 6.3).
VAPR_HD constexpr uint32_t e8m0_from_exponent(int e) {
  const int clamped = e < kE8M0MinExponent ? kE8M0MinExponent : (e > kE8M0MaxExponent ? kE8M0MaxExponent : e);
  return static_cast<uint32_t>(clamped + kE8M0Bias);
}

/// The exponent of a non-NaN code: its value is 2^e8m0_exponent(code).
VAPR_HD constexpr int e8m0_exponent(uint32_t code) { return static_cast<int>(code & 0xFFu) - kE8M0Bias; }

/// E8M0 code (low 8 bits) -> FP32 bits, exactly; NaN gives the quiet NaN 0x7FC00000.
VAPR_HD constexpr uint32_t e8m0_to_fp32(uint32_t code) {
  code &= 0xFFu;
  if (code == kE8M0Nan) return 0x7FC00000u;
  if (code == 0) return 0x00400000u;  // 2^-127 is below FP32's normal range: a subnormal
  return code << 23;                  // same bias as FP32: the code is the exponent field
}

/// FP32 bits -> E8M0 code (see the file comment for every rule).
VAPR_HD constexpr uint32_t fp32_to_e8m0(uint32_t bits, E8M0Rounding rounding, bool saturate = false) {
  const uint32_t exp_field = (bits >> 23) & 0xFFu;
  const uint32_t frac = bits & 0x7FFFFFu;
  if (exp_field == 0xFFu && frac != 0) return kE8M0Nan;                 // NaN
  if ((bits >> 31) != 0 || (bits & 0x7FFFFFFFu) == 0) return kE8M0Nan;  // negative or zero
  if (exp_field == 0xFFu) return saturate ? 0xFEu : kE8M0Nan;           // +Inf
  // x = sig * 2^(base - 23) with the leading bit of sig at `lead`: k = lead + base - 23.
  const uint32_t sig = exp_field == 0 ? frac : (frac | 0x800000u);
  const int lead = detail::msb_index(sig);
  const int k = (exp_field == 0 ? -126 : static_cast<int>(exp_field) - 127) - (23 - lead);
  const uint32_t below = sig & ((1u << lead) - 1u);  // the bits of t after the leading 1
  bool up = false;
  switch (rounding) {
    case E8M0Rounding::kTowardZero: break;
    case E8M0Rounding::kUp: up = below != 0; break;
    case E8M0Rounding::kNearestUp: up = lead > 0 && ((below >> (lead - 1)) & 1u) != 0; break;
  }
  const int e = k + (up ? 1 : 0);
  if (e < kE8M0MinExponent) return 0;
  if (e > kE8M0MaxExponent) return saturate ? 0xFEu : kE8M0Nan;
  return static_cast<uint32_t>(e + kE8M0Bias);
}

}  // namespace vapr::core
