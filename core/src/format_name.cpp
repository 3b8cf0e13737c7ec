// Parsing and printing of format names; see format_name.h for the grammar.
#include "vapr/core/format_name.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <vector>

#include "vapr/core/catalog.h"
#include "vapr/core/error.h"

namespace vapr::core {
namespace {

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::vector<std::string_view> split(std::string_view text, char separator) {
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (true) {
    const size_t end = text.find(separator, start);
    parts.push_back(text.substr(start, end == std::string_view::npos ? end : end - start));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

// Parses a whole decimal number of at most two digits; false if `text` is anything else.
bool parse_small_int(std::string_view text, int& value) {
  if (text.empty() || text.size() > 2) return false;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  return ec == std::errc() && end == text.data() + text.size();
}

[[noreturn]] void fail(std::string_view text, const std::string& what) {
  throw ConfigError(fmt::format("format '{}': {}. {}", text, what, format_grammar_help()));
}

FpFormat parse_base(std::string_view text, const std::string& base) {
  if (base == "e8m0")  // would read as E8M0 below, which no specials choice makes valid
    fail(text,
         "e8m0 is OCP MX's unsigned power-of-two scale type, outside the signed EkMj "
         "grammar (it is a block format's scale, e.g. of mxfp4)");
  for (const NamedFormat& preset : kPresets)
    if (base == preset.name) return preset.format;
  // EkMj
  if (base.size() >= 4 && base[0] == 'e') {
    const size_t m_pos = base.find('m', 1);
    int e = 0;
    int m = 0;
    if (m_pos != std::string::npos && parse_small_int(std::string_view(base).substr(1, m_pos - 1), e) &&
        parse_small_int(std::string_view(base).substr(m_pos + 1), m)) {
      if (e < 1 || e > 8) fail(text, fmt::format("exponent bits E = {} is outside 1..8", e));
      if (m < 0 || m > 23) fail(text, fmt::format("mantissa bits M = {} is outside 0..23", m));
      return default_format_for(e, m);
    }
  }
  if (base.rfind("mxfp", 0) == 0 || base == "nvfp4")
    fail(text, fmt::format("unknown format name '{}' (a block-scaled format: block formats are "
                           "read where a block format is expected)",
                           base));
  fail(text, fmt::format("unknown format name '{}'", base));
}

}  // namespace

std::string_view format_grammar_help() {
  return "Valid forms: name[:option]..., case-insensitive; name is a preset (e4m3fn, e5m2, "
         "e3m2fn, e2m3fn, e2m1fn, fp16, bf16, fp32) or EkMj with k = 1..8 exponent bits and "
         "j = 0..23 mantissa bits (e.g. E3M2); options: sat, nosat, rne, rtz, sr, ftz, ieee, "
         "nanonly, finite (e.g. e4m3fn:nosat, fp16:sat, e2m5:rtz:ftz)";
}

FpFormat parse_format(std::string_view text) {
  const std::string lowered = lower(text);
  const std::vector<std::string_view> parts = split(lowered, ':');
  FpFormat format = parse_base(text, std::string(parts[0]));
  for (size_t i = 1; i < parts.size(); ++i) {
    const std::string_view option = parts[i];
    if (option == "sat")
      format.overflow = Overflow::kSaturate;
    else if (option == "nosat")
      format.overflow = Overflow::kInfOrNan;
    else if (option == "rne")
      format.rounding = Rounding::kNearestEven;
    else if (option == "rtz")
      format.rounding = Rounding::kTowardZero;
    else if (option == "sr")
      format.rounding = Rounding::kStochastic;
    else if (option == "ftz")
      format.subnormals = Subnormals::kFlush;
    else if (option == "ieee")
      format.specials = Specials::kIeee;
    else if (option == "nanonly")
      format.specials = Specials::kNanOnly;
    else if (option == "finite")
      format.specials = Specials::kFinite;
    else
      fail(text, fmt::format("unknown option '{}'", option));
  }
  if (const char* reason = format.invalid_reason()) fail(text, reason);
  return format;
}

std::string_view block_format_grammar_help() {
  return "Valid block formats (case-insensitive, no options): mxfp8e4m3, mxfp8e5m2, mxfp6e2m3, "
         "mxfp6e3m2, mxfp4 (or mxfp4e2m1), nvfp4";
}

BlockFormat parse_block_format(std::string_view text) {
  const std::string lowered = lower(text);
  if (lowered == "mxfp4e2m1") return kMxfp4;
  for (const NamedBlockFormat& entry : kBlockFormats)
    if (lowered == entry.name) return entry.format;
  std::string what = "unknown name";
  if (lowered.find(':') != std::string::npos)
    what += " (block formats take no options)";
  else if (lowered == "e8m0")
    what += " (e8m0 is the scale type of the MX formats, not a block format)";
  throw ConfigError(fmt::format("block format '{}': {}. {}", text, what, block_format_grammar_help()));
}

bool is_block_format_name(std::string_view text) {
  const std::string lowered = lower(text);
  return lowered.rfind("mxfp", 0) == 0 || lowered.rfind("nvfp", 0) == 0;
}

std::string block_format_name(const BlockFormat& format) {
  for (const NamedBlockFormat& entry : kBlockFormats)
    if (format == entry.format) return std::string(entry.name);
  return "?";
}

ScaleType parse_scale_type(std::string_view text) {
  const std::string lowered = lower(text);
  if (lowered == "e8m0") return ScaleType::kE8M0;
  if (lowered == "e4m3fn") return ScaleType::kE4M3;
  throw ConfigError(fmt::format("scale type '{}': unknown; valid: e8m0 (OCP MX), e4m3fn (NVFP4)", text));
}

std::string_view to_string(ScaleType scale) { return scale == ScaleType::kE8M0 ? "e8m0" : "e4m3fn"; }

std::string format_name(const FpFormat& format) {
  for (const NamedFormat& preset : kPresets)
    if (format == preset.format) return std::string(preset.name);
  const FpFormat base = default_format_for(format.exp_bits, format.man_bits);
  std::string name = fmt::format("E{}M{}", format.exp_bits, format.man_bits);
  if (format.specials != base.specials) name += fmt::format(":{}", to_string(format.specials));
  if (format.overflow != base.overflow) name += format.overflow == Overflow::kSaturate ? ":sat" : ":nosat";
  if (format.rounding == Rounding::kTowardZero) name += ":rtz";
  if (format.rounding == Rounding::kStochastic) name += ":sr";
  if (format.subnormals == Subnormals::kFlush) name += ":ftz";
  return name;
}

std::string_view to_string(Specials specials) {
  switch (specials) {
    case Specials::kIeee: return "ieee";
    case Specials::kNanOnly: return "nanonly";
    case Specials::kFinite: return "finite";
  }
  return "?";
}
std::string_view to_string(Overflow overflow) { return overflow == Overflow::kSaturate ? "saturate" : "inf-or-nan"; }
std::string_view to_string(Rounding rounding) {
  switch (rounding) {
    case Rounding::kNearestEven: return "nearest-even";
    case Rounding::kTowardZero: return "toward-zero";
    case Rounding::kStochastic: return "stochastic";
  }
  return "?";
}
std::string_view to_string(Subnormals subnormals) { return subnormals == Subnormals::kKeep ? "keep" : "flush"; }

}  // namespace vapr::core
