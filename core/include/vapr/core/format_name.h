// Text names of formats: `name[:option]...`, case-insensitive (DESIGN.md "Formats").
//
// name:    a preset (e4m3fn e5m2 e3m2fn e2m3fn e2m1fn fp16 bf16 fp32) or EkMj
//          (k = 1..8 exponent bits, j = 0..23 mantissa bits; the catalog entry if one exists).
// options: sat nosat (overflow), rne rtz sr (rounding), ftz (flush subnormal results),
//          ieee nanonly finite (specials; vapr's addition, for formats outside the catalog).
#pragma once

#include <string>
#include <string_view>

#include "vapr/core/fp_format.h"

namespace vapr::core {

/// Parses a format name; throws vapr::ConfigError naming the bad part and the valid forms.
FpFormat parse_format(std::string_view text);

/// The shortest name that parse_format() maps back to `format`: a preset name if the format
/// is one, else EkMj plus the options that differ from EkMj's default.
std::string format_name(const FpFormat& format);

/// Human-readable names of the enum values ("ieee", "saturate", "nearest-even", ...).
std::string_view to_string(Specials specials);
std::string_view to_string(Overflow overflow);
std::string_view to_string(Rounding rounding);
std::string_view to_string(Subnormals subnormals);

/// The one-paragraph description of the grammar used in error messages and --help.
std::string_view format_grammar_help();

}  // namespace vapr::core
