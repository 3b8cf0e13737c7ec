// Text names of formats: `name[:option]...`, case-insensitive (DESIGN.md "Formats").
//
// name:    a preset (e4m3fn e5m2 e3m2fn e2m3fn e2m1fn fp16 bf16 fp32) or EkMj
//          (k = 1..8 exponent bits, j = 0..23 mantissa bits; the catalog entry if one exists).
// options: sat nosat (overflow), rne rtz sr (rounding), ftz (flush subnormal results),
//          ieee nanonly finite (specials; vapr's addition, for formats outside the catalog).
//
// Block-scaled formats (block_format.h) have their own names, read by parse_block_format:
// mxfp8e4m3 mxfp8e5m2 mxfp6e2m3 mxfp6e3m2 mxfp4 (= mxfp4e2m1) nvfp4, no options (the OCP and
// NVIDIA rules fix rounding, saturation and block size). `e8m0`, MX's unsigned scale type, is
// not an EkMj format (e8m0.h says why): parse_scale_type reads it, and parse_format rejects it
// with a message that says so.
#pragma once

#include <string>
#include <string_view>

#include "vapr/core/block_format.h"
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

/// Parses a block format name (see the file comment); throws vapr::ConfigError naming the input.
BlockFormat parse_block_format(std::string_view text);
/// Whether `text` is spelt as a block format (mxfp..., nvfp...): which of the two parsers a
/// precision configuration's format goes to, so a misspelt block name gets the block grammar.
bool is_block_format_name(std::string_view text);

/// The canonical name of a block format (kBlockFormats); "?" for one that is not listed there.
std::string block_format_name(const BlockFormat& format);

/// Parses a scale type name: `e8m0` (OCP MX) or `e4m3fn` (NVFP4's block scale).
ScaleType parse_scale_type(std::string_view text);
std::string_view to_string(ScaleType scale);

/// The one-paragraph description of the grammar used in error messages and --help.
std::string_view format_grammar_help();

/// The same for block format names.
std::string_view block_format_grammar_help();

}  // namespace vapr::core
