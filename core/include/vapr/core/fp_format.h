// FpFormat: one narrow floating-point format, exactly as DESIGN.md "Formats" defines it.
//
// A format is a sign bit, ExpBits exponent bits (1..8) and ManBits mantissa bits (0..23),
// with the fixed bias 2^(E-1)-1, plus four explicit choices: which codes are special,
// what overflow produces, how to round, and whether subnormal results survive.
// The struct is a trivially copyable aggregate so that kernels take it by value.
#pragma once

#include <cstdint>

#include "vapr/core/host_device.h"

namespace vapr::core {

/// Which codes are not finite numbers.
enum class Specials : uint8_t {
  kIeee,     ///< top exponent field holds +-Inf (mantissa 0) and NaNs (mantissa != 0)
  kNanOnly,  ///< no Inf; only S.1..1.1..1 is NaN (OCP FP8 E4M3)
  kFinite,   ///< every code is a finite number (OCP MX FP6/FP4)
};

/// What a finite result beyond the largest finite value becomes.
enum class Overflow : uint8_t {
  kSaturate,  ///< the largest finite value of the same sign (Inf inputs too: CUDA SATFINITE)
  kInfOrNan,  ///< Inf for kIeee formats, NaN for kNanOnly formats (not valid for kFinite)
};

/// How an inexact result is rounded (IEEE 754-2019 4.3).
enum class Rounding : uint8_t {
  kNearestEven,  ///< roundTiesToEven (4.3.1)
  kTowardZero,   ///< roundTowardZero (4.3.2)
  kStochastic,   ///< up with probability equal to the discarded fraction; see convert.h
};

/// Whether subnormal results are kept or flushed to a signed zero (test after rounding).
enum class Subnormals : uint8_t { kKeep, kFlush };

struct FpFormat {
  int8_t exp_bits = 8;
  int8_t man_bits = 23;
  Specials specials = Specials::kIeee;
  Overflow overflow = Overflow::kInfOrNan;
  Rounding rounding = Rounding::kNearestEven;
  Subnormals subnormals = Subnormals::kKeep;

  /// Bits of one code: sign + exponent + mantissa.
  VAPR_HD constexpr int width() const { return 1 + exp_bits + man_bits; }
  VAPR_HD constexpr int bias() const { return (1 << (exp_bits - 1)) - 1; }
  /// Unbiased exponent of the smallest normal number (also that of every subnormal's quantum,
  /// before the mantissa shift).
  VAPR_HD constexpr int min_normal_exponent() const { return 1 - bias(); }
  VAPR_HD constexpr uint32_t sign_mask() const { return 1u << (exp_bits + man_bits); }
  VAPR_HD constexpr uint32_t magnitude_mask() const { return sign_mask() - 1u; }
  VAPR_HD constexpr uint32_t code_mask() const { return (sign_mask() << 1) - 1u; }
  VAPR_HD constexpr uint32_t man_mask() const { return (1u << man_bits) - 1u; }
  VAPR_HD constexpr uint32_t exp_field_max() const { return (1u << exp_bits) - 1u; }

  /// Magnitude bits (code without sign) of the largest finite value.
  VAPR_HD constexpr uint32_t max_finite_magnitude() const {
    switch (specials) {
      case Specials::kIeee: return (exp_field_max() << man_bits) - 1u;
      case Specials::kNanOnly: return magnitude_mask() - 1u;
      case Specials::kFinite: break;
    }
    return magnitude_mask();
  }
  /// Magnitude bits of +Inf; meaningful only for kIeee.
  VAPR_HD constexpr uint32_t inf_magnitude() const { return exp_field_max() << man_bits; }
  /// Magnitude bits of the NaN that encode() produces (quiet NaN, no payload); not for kFinite.
  VAPR_HD constexpr uint32_t nan_magnitude() const {
    return specials == Specials::kIeee ? inf_magnitude() | (1u << (man_bits - 1)) : magnitude_mask();
  }
  VAPR_HD constexpr bool has_nan() const { return specials != Specials::kFinite; }
  VAPR_HD constexpr bool has_inf() const { return specials == Specials::kIeee; }

  /// Codes of this width that fit one 32-bit word (lane 0 in the least significant bits).
  VAPR_HD constexpr int values_per_word() const { return 32 / width(); }

  /// Why this format is not usable, or nullptr if it is. Limits:
  /// - E 1..8, M 0..23 (DESIGN.md);
  /// - kIeee needs E >= 2 and M >= 1 (else no finite normal numbers, or no NaN code);
  /// - kNanOnly needs E + M >= 2 (else the only non-zero code is the NaN);
  /// - E = 8 needs kIeee: other specials give finite values at or above 2^128, which FP32 cannot
  ///   hold, so decode() could not be exact;
  /// - kFinite has no Inf or NaN to overflow to, so it needs Overflow::kSaturate.
  VAPR_HD constexpr const char* invalid_reason() const {
    if (exp_bits < 1 || exp_bits > 8) return "exponent bits E must be in 1..8";
    if (man_bits < 0 || man_bits > 23) return "mantissa bits M must be in 0..23";
    if (specials == Specials::kIeee && (exp_bits < 2 || man_bits < 1)) return "ieee specials need E >= 2 and M >= 1";
    if (specials == Specials::kNanOnly && exp_bits + man_bits < 2) return "nanonly specials need E + M >= 2";
    if (exp_bits == 8 && specials != Specials::kIeee)
      return "E = 8 needs ieee specials (finite values >= 2^128 do not fit FP32)";
    if (specials == Specials::kFinite && overflow != Overflow::kSaturate)
      return "a finite format has no Inf or NaN: overflow must saturate";
    return nullptr;
  }
  VAPR_HD constexpr bool is_valid() const { return invalid_reason() == nullptr; }

  /// FP32 itself: encode and decode are the identity (apart from quieting signalling NaNs).
  VAPR_HD constexpr bool is_fp32() const { return exp_bits == 8 && man_bits == 23; }

  VAPR_HD constexpr bool operator==(const FpFormat&) const = default;
};

}  // namespace vapr::core
