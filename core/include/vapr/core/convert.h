// The one definition of FP32 <-> FPn conversion that everything in vapr is checked against.
//
// Conversion follows berkeley-hardfloat's shape: unpack the FP32 input into a RawFloat
// (raw_from_fp32), round it onto the target format's grid (round_raw), then pack the result
// into a code (fpn_from_raw). The rules the design leaves to this library:
//
// * Nearest-even, toward zero: IEEE 754-2019 4.3.1 / 4.3.2, with overflow decided on the
//   rounded result as if the exponent were unbounded (7.4). Round toward zero never overflows
//   a finite input to Inf or NaN: it gives the largest finite value (7.4).
// * Stochastic rounding: the caller passes one 32-bit random word R per value. Let W be the
//   32 bits just below the kept LSB of the exact input (zero-filled when fewer bits are
//   discarded; bits further down are ignored). The magnitude rounds up iff W + R >= 2^32,
//   i.e. with probability W / 2^32. An exact input (W = 0 and nothing below) never moves.
// * Subnormal flush (Subnormals::kFlush) tests the rounded result: a value that rounds up to
//   the smallest normal number survives. The zero keeps the input's sign.
// * Subnormal FP32 inputs are converted exactly (no input flush).
// * NaN inputs: kIeee gives sign | all-ones exponent | quiet bit | the top M-1 payload bits
//   (so FP32 -> FP32 is the identity except that a signalling NaN is quieted); kNanOnly gives
//   sign | all ones; kFinite gives +max finite, as CUDA's __nv_cvt_float_to_fp6/fp4 do.
// * Inf inputs: Inf where the format has one and overflow is kInfOrNan; NaN for kNanOnly with
//   kInfOrNan (as CUDA's __NV_NOSAT); otherwise the largest finite value of the same sign.
// * Decode is exact (every FPn value is an FP32 value). A NaN code decodes to a quiet FP32 NaN
//   with the same sign and its payload bits at the top of the FP32 mantissa.
#pragma once

#include <cstdint>

#include "vapr/core/fp_format.h"
#include "vapr/core/host_device.h"

namespace vapr::core {

/// An unpacked floating-point value. When it is finite and non-zero its value is
/// (-1)^sign * sig * 2^exp, with sig an integer; flags override the numeric fields.
struct RawFloat {
  bool is_nan = false;
  bool is_inf = false;
  bool is_zero = false;
  bool sign = false;
  int32_t exp = 0;
  uint32_t sig = 0;
  uint32_t nan_payload = 0;  ///< FP32 mantissa bits of a NaN input
};

/// Tie-breaking rule of round-to-nearest, given whether the code of the candidate below the
/// tie is odd. Parameterised only so that the test suite can show it catches a wrong rule
/// (ties away from zero); production code uses TiesToEven (IEEE 754-2019 4.3.1: the result
/// is the one with an even least significant digit, i.e. an even code).
struct TiesToEven {
  VAPR_HD static constexpr bool round_up_on_tie(bool lower_code_odd) { return lower_code_odd; }
};

VAPR_HD constexpr RawFloat raw_from_fp32(uint32_t bits) {
  RawFloat raw;
  raw.sign = (bits >> 31) != 0;
  const uint32_t exp_field = (bits >> 23) & 0xFFu;
  const uint32_t frac = bits & 0x7FFFFFu;
  if (exp_field == 0xFFu) {
    raw.is_nan = frac != 0;
    raw.is_inf = frac == 0;
    raw.nan_payload = frac;
  } else if (exp_field == 0) {
    raw.is_zero = frac == 0;
    raw.sig = frac;
    raw.exp = -149;
  } else {
    raw.sig = frac | 0x800000u;
    raw.exp = static_cast<int32_t>(exp_field) - 150;
  }
  return raw;
}

/// A finite value rounded onto the format's grid: magnitude = sig * 2^exp where exp is the
/// quantum exponent and sig < 2^(M+2). Overflow is not applied yet.
struct RoundedFloat {
  bool sign = false;
  int32_t exp = 0;
  uint32_t sig = 0;
};

/// Rounds a finite non-zero RawFloat to the quantum of `format` (see the file comment).
template <class TieRule = TiesToEven>
VAPR_HD constexpr RoundedFloat round_raw(const RawFloat& raw, const FpFormat& format, uint32_t random_bits) {
  RoundedFloat out;
  out.sign = raw.sign;
  const int lead = raw.exp + detail::msb_index(raw.sig);  // exponent of the leading bit
  const int min_exp = format.min_normal_exponent();
  const int quantum = (lead > min_exp ? lead : min_exp) - format.man_bits;
  const int shift = quantum - raw.exp;  // input bits below the kept LSB
  out.exp = quantum;
  if (shift <= 0) {  // exact: the format has at least the input's precision here
    out.sig = raw.sig << -shift;
    return out;
  }
  // kept = sig >> shift; window = the 32 bits below the kept LSB; sticky = anything below that.
  const uint64_t sig64 = raw.sig;
  const uint32_t kept = shift >= 32 ? 0u : static_cast<uint32_t>(sig64 >> shift);
  uint32_t window;
  bool sticky;
  if (shift <= 32) {
    window = static_cast<uint32_t>((sig64 << (32 - shift)) & 0xFFFFFFFFu);
    sticky = false;
  } else if (shift < 64) {
    window = static_cast<uint32_t>(sig64 >> (shift - 32));
    sticky = (sig64 & ((uint64_t{1} << (shift - 32)) - 1)) != 0;
  } else {
    window = 0;
    sticky = true;  // sig != 0
  }
  // The candidate below is kept * 2^quantum. With a mantissa, its code ends in kept's LSB.
  // With M = 0 every kept bit is the hidden bit (kept is 0 or 1), so the code's LSB is the
  // exponent field's, quantum + bias; kept == 0 is the code 0.
  const bool lower_code_odd =
      format.man_bits > 0 ? (kept & 1u) != 0 : kept != 0 && ((quantum + format.bias()) & 1) != 0;
  bool up = false;
  switch (format.rounding) {
    case Rounding::kNearestEven:
      up = window > 0x80000000u || (window == 0x80000000u && (sticky || TieRule::round_up_on_tie(lower_code_odd)));
      break;
    case Rounding::kTowardZero: break;
    case Rounding::kStochastic: up = uint64_t{window} + random_bits >= (uint64_t{1} << 32); break;
  }
  out.sig = kept + (up ? 1u : 0u);
  return out;
}

/// Packs a rounded value into a code: normalisation carry, overflow rule, subnormal flush.
VAPR_HD constexpr uint32_t fpn_from_rounded(RoundedFloat r, const FpFormat& format) {
  const uint32_t sign = r.sign ? format.sign_mask() : 0u;
  const int m = format.man_bits;
  if (r.sig == 0) return sign;
  if (r.sig >> (m + 1)) {  // rounding carried into a new binade: sig == 2^(M+1)
    r.sig >>= 1;
    r.exp += 1;
  }
  uint64_t magnitude;
  if (r.sig < (1u << m)) {  // subnormal: only possible at the smallest quantum
    if (format.subnormals == Subnormals::kFlush) return sign;
    magnitude = r.sig;
  } else {
    const int64_t exp_field = int64_t{r.exp} + m + format.bias();
    magnitude = (static_cast<uint64_t>(exp_field) << m) | (r.sig & format.man_mask());
  }
  if (magnitude > format.max_finite_magnitude()) {
    const bool to_special = format.overflow == Overflow::kInfOrNan && format.rounding != Rounding::kTowardZero &&
                            format.specials != Specials::kFinite;
    if (!to_special) return sign | format.max_finite_magnitude();
    return sign | (format.specials == Specials::kIeee ? format.inf_magnitude() : format.nan_magnitude());
  }
  return sign | static_cast<uint32_t>(magnitude);
}

/// The code of a non-finite or zero RawFloat.
VAPR_HD constexpr uint32_t fpn_from_special(const RawFloat& raw, const FpFormat& format) {
  const uint32_t sign = raw.sign ? format.sign_mask() : 0u;
  if (raw.is_zero) return sign;
  if (raw.is_nan) {
    switch (format.specials) {
      case Specials::kIeee: {
        const int m = format.man_bits;
        const uint32_t payload = (raw.nan_payload >> (23 - m)) & (format.man_mask() >> 1);
        return sign | format.nan_magnitude() | payload;
      }
      case Specials::kNanOnly: return sign | format.nan_magnitude();
      case Specials::kFinite: break;
    }
    return format.max_finite_magnitude();  // +max, whatever the sign (CUDA FP6/FP4)
  }
  // Inf
  if (format.overflow == Overflow::kInfOrNan && format.specials != Specials::kFinite)
    return sign | (format.specials == Specials::kIeee ? format.inf_magnitude() : format.nan_magnitude());
  return sign | format.max_finite_magnitude();
}

/// FP32 bits -> FPn code (low width() bits). `random_bits` is used only by kStochastic.
template <class TieRule = TiesToEven>
VAPR_HD constexpr uint32_t fp32_to_fpn(uint32_t fp32_bits, const FpFormat& format, uint32_t random_bits = 0) {
  const RawFloat raw = raw_from_fp32(fp32_bits);
  if (raw.is_nan || raw.is_inf || raw.is_zero) return fpn_from_special(raw, format);
  return fpn_from_rounded(round_raw<TieRule>(raw, format, random_bits), format);
}

/// FPn code (low width() bits; higher bits ignored) -> FP32 bits, exactly.
VAPR_HD constexpr uint32_t fpn_to_fp32(uint32_t code, const FpFormat& format) {
  const int m = format.man_bits;
  const uint32_t sign = (code & format.sign_mask()) ? 0x80000000u : 0u;
  const uint32_t magnitude = code & format.magnitude_mask();
  const uint32_t exp_field = magnitude >> m;
  const uint32_t man = magnitude & format.man_mask();
  if (format.specials == Specials::kIeee && exp_field == format.exp_field_max())
    return man == 0 ? sign | 0x7F800000u : sign | 0x7FC00000u | (man << (23 - m));
  if (format.specials == Specials::kNanOnly && magnitude == format.magnitude_mask()) return sign | 0x7FC00000u;
  if (exp_field == 0) {
    if (man == 0) return sign;
    if (format.exp_bits == 8) return sign | (man << (23 - m));  // an FP32 subnormal too
    const int lead = detail::msb_index(man);
    const uint32_t fp32_exp = static_cast<uint32_t>(format.min_normal_exponent() - m + lead + 127);
    return sign | (fp32_exp << 23) | ((man << (23 - lead)) & 0x7FFFFFu);
  }
  const uint32_t fp32_exp = static_cast<uint32_t>(static_cast<int>(exp_field) - format.bias() + 127);
  return sign | (fp32_exp << 23) | (man << (23 - m));
}

/// float -> FPn code.
VAPR_HD inline uint32_t encode(float value, const FpFormat& format, uint32_t random_bits = 0) {
  return fp32_to_fpn(detail::bits_from_float(value), format, random_bits);
}

/// FPn code -> float.
VAPR_HD inline float decode(uint32_t code, const FpFormat& format) {
  return detail::float_from_bits(fpn_to_fp32(code, format));
}

/// The value `value` takes when stored in `format` and read back ("fake quantisation").
VAPR_HD inline float round_trip(float value, const FpFormat& format, uint32_t random_bits = 0) {
  return decode(encode(value, format, random_bits), format);
}

}  // namespace vapr::core
