// Named formats: the standard presets and the 21-format search catalog of DESIGN.md.
//
// One documented difference from DESIGN.md: the catalog's E8M1 uses ieee specials (with
// saturation) instead of `finite`. A finite E8M1 would have codes of value 2^128 and
// 1.5 * 2^128, which FP32 cannot hold, and FLT_MAX would round onto one of them, so neither
// encode nor decode could be exact. With ieee specials those codes are Inf/NaN and the
// format keeps every finite E8M1 value of magnitude below 2^128; its width is unchanged.
#pragma once

#include <array>
#include <string_view>

#include "vapr/core/fp_format.h"

namespace vapr::core {

struct NamedFormat {
  std::string_view name;
  FpFormat format;
};

namespace detail {
constexpr FpFormat make_format(int e, int m, Specials s, Overflow o) {
  FpFormat f;
  f.exp_bits = static_cast<int8_t>(e);
  f.man_bits = static_cast<int8_t>(m);
  f.specials = s;
  f.overflow = o;
  return f;
}
constexpr FpFormat finite_sat(int e, int m) { return make_format(e, m, Specials::kFinite, Overflow::kSaturate); }
}  // namespace detail

inline constexpr FpFormat kE4M3Fn = detail::make_format(4, 3, Specials::kNanOnly, Overflow::kSaturate);
inline constexpr FpFormat kE5M2 = detail::make_format(5, 2, Specials::kIeee, Overflow::kSaturate);
inline constexpr FpFormat kE3M2Fn = detail::finite_sat(3, 2);
inline constexpr FpFormat kE2M3Fn = detail::finite_sat(2, 3);
inline constexpr FpFormat kE2M1Fn = detail::finite_sat(2, 1);
inline constexpr FpFormat kFp16 = detail::make_format(5, 10, Specials::kIeee, Overflow::kInfOrNan);
inline constexpr FpFormat kBf16 = detail::make_format(8, 7, Specials::kIeee, Overflow::kInfOrNan);
inline constexpr FpFormat kFp32 = detail::make_format(8, 23, Specials::kIeee, Overflow::kInfOrNan);

/// Presets with their standard defaults (DESIGN.md "Formats").
inline constexpr std::array<NamedFormat, 8> kPresets = {{
    {"e4m3fn", kE4M3Fn},
    {"e5m2", kE5M2},
    {"e3m2fn", kE3M2Fn},
    {"e2m3fn", kE2M3Fn},
    {"e2m1fn", kE2M1Fn},
    {"fp16", kFp16},
    {"bf16", kBf16},
    {"fp32", kFp32},
}};

/// The search catalog: every split with E >= 2, M >= 1 at widths 4, 5, 6, 8, 10, plus E5M10,
/// E8M7 and E8M23. All round to nearest-even, keep subnormals and saturate.
inline constexpr std::array<NamedFormat, 21> kCatalog = {{
    {"E2M1", detail::finite_sat(2, 1)},
    {"E2M2", detail::finite_sat(2, 2)},
    {"E3M1", detail::finite_sat(3, 1)},
    {"E2M3", detail::finite_sat(2, 3)},
    {"E3M2", detail::finite_sat(3, 2)},
    {"E4M1", detail::finite_sat(4, 1)},
    {"E2M5", detail::finite_sat(2, 5)},
    {"E3M4", detail::finite_sat(3, 4)},
    {"E4M3", kE4M3Fn},
    {"E5M2", kE5M2},
    {"E6M1", detail::finite_sat(6, 1)},
    {"E2M7", detail::finite_sat(2, 7)},
    {"E3M6", detail::finite_sat(3, 6)},
    {"E4M5", detail::finite_sat(4, 5)},
    {"E5M4", detail::finite_sat(5, 4)},
    {"E6M3", detail::finite_sat(6, 3)},
    {"E7M2", detail::finite_sat(7, 2)},
    {"E8M1", detail::make_format(8, 1, Specials::kIeee, Overflow::kSaturate)},
    {"E5M10", detail::make_format(5, 10, Specials::kIeee, Overflow::kSaturate)},
    {"E8M7", detail::make_format(8, 7, Specials::kIeee, Overflow::kSaturate)},
    {"E8M23", kFp32},
}};

/// The format a bare `EkMj` name means: its catalog entry if it has one; otherwise ieee
/// with saturation for E = 8 (see FpFormat::invalid_reason) and finite elsewhere.
constexpr FpFormat default_format_for(int exp_bits, int man_bits) {
  for (const NamedFormat& entry : kCatalog)
    if (entry.format.exp_bits == exp_bits && entry.format.man_bits == man_bits) return entry.format;
  if (exp_bits == 8) return detail::make_format(8, man_bits, Specials::kIeee, Overflow::kSaturate);
  return detail::finite_sat(exp_bits, man_bits);
}

}  // namespace vapr::core
