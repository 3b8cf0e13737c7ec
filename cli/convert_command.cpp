// `vapr convert`: encode values into a format and show every field of the result.
#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "vapr/core/convert.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"

namespace vapr::cli {
namespace {

struct ConvertOptions {
  std::string format = "e4m3fn";
  std::string rounding;
  std::string random = "0";
  bool json = false;
  std::vector<std::string> values;
};

// A value is a decimal (or inf/nan) or an FP32 bit pattern 0xXXXXXXXX.
uint32_t parse_value(const std::string& text) {
  if (text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X')) {
    char* end = nullptr;
    errno = 0;
    const unsigned long long bits = std::strtoull(text.c_str() + 2, &end, 16);
    if (*end != '\0' || errno != 0 || text.size() > 10 || bits > 0xFFFFFFFFull)
      throw ConfigError(fmt::format("value '{}': expected a 32-bit pattern 0x0..0xFFFFFFFF", text));
    return static_cast<uint32_t>(bits);
  }
  char* end = nullptr;
  errno = 0;
  const float value = std::strtof(text.c_str(), &end);
  if (text.empty() || *end != '\0')
    throw ConfigError(
        fmt::format("value '{}': not a number (expected a decimal such as 1.5e-3, "
                    "inf, nan, or FP32 bits such as 0x3fc00000)",
                    text));
  if (std::isinf(value) && errno == ERANGE)
    throw ConfigError(fmt::format("value '{}': outside the FP32 range (|x| <= 3.4028235e38)", text));
  return core::detail::bits_from_float(value);
}

uint32_t parse_random(const std::string& text) {
  char* end = nullptr;
  errno = 0;
  // Base 10, or 16 after "0x": a leading zero is not octal (01000000000 is one billion).
  const bool hex = text.rfind("0x", 0) == 0 || text.rfind("0X", 0) == 0;
  const unsigned long long word = std::strtoull(text.c_str(), &end, hex ? 16 : 10);
  if (text.empty() || *end != '\0' || errno != 0 || word > 0xFFFFFFFFull || text[0] == '-')
    throw ConfigError(fmt::format("--random '{}': expected a 32-bit word (decimal or 0x hex)", text));
  return static_cast<uint32_t>(word);
}

std::string binary_fields(uint32_t code, const core::FpFormat& f) {
  std::string out;
  for (int bit = f.width() - 1; bit >= 0; --bit) {
    out += ((code >> bit) & 1u) ? '1' : '0';
    if (bit == f.width() - 1 || (bit == f.man_bits && f.man_bits > 0)) out += '.';
  }
  return out;
}

void run(const ConvertOptions& o) {
  core::FpFormat format = core::parse_format(o.format);
  if (!o.rounding.empty()) format = core::parse_format(o.format + ":" + o.rounding);
  const uint32_t random = parse_random(o.random);
  const std::string name = core::format_name(format);
  if (!o.json)
    fmt::print("format {} (E{} M{} bias {}, {} rounding)\n", name, format.exp_bits, format.man_bits, format.bias(),
               core::to_string(format.rounding));
  for (const std::string& text : o.values) {
    const uint32_t in_bits = parse_value(text);
    const uint32_t code = core::fp32_to_fpn(in_bits, format, random);
    const uint32_t out_bits = core::fpn_to_fp32(code, format);
    const float in = core::detail::float_from_bits(in_bits);
    const float out = core::detail::float_from_bits(out_bits);
    const double rel = (std::isfinite(in) && in != 0.0f && std::isfinite(out))
                           ? std::fabs((static_cast<double>(out) - in) / in)
                           : (in == 0.0f && out == 0.0f ? 0.0 : NAN);
    const int hex_digits = (format.width() + 3) / 4;
    if (o.json) {
      nlohmann::ordered_json j;
      j["input"] = text;
      j["input_bits"] = fmt::format("0x{:08x}", in_bits);
      j["format"] = name;
      j["code"] = fmt::format("0x{:0{}x}", code, hex_digits);
      j["code_binary"] = binary_fields(code, format);
      j["decoded"] = std::isfinite(out) ? nlohmann::ordered_json(out) : nlohmann::ordered_json(fmt::format("{}", out));
      j["decoded_bits"] = fmt::format("0x{:08x}", out_bits);
      j["relative_error"] = std::isnan(rel) ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(rel);
      fmt::print("{}\n", j.dump());
    } else {
      fmt::print("  {:>14} (0x{:08x}) -> code 0x{:0{}x} [{}] -> {:<14} (0x{:08x})  rel.err {}\n",
                 fmt::format("{:.9g}", in), in_bits, code, hex_digits, binary_fields(code, format),
                 fmt::format("{:.9g}", out), out_bits,
                 std::isnan(rel) ? std::string("n/a") : fmt::format("{:.3e}", rel));
    }
  }
}

}  // namespace

void add_convert_command(CLI::App& app) {
  auto o = std::make_shared<ConvertOptions>();
  auto* cmd = app.add_subcommand("convert", "Encode FP32 values into a format and decode them back");
  cmd->add_option("-f,--format", o->format, "Target format, e.g. e4m3fn, E3M2, fp16:sat, e2m5:rtz:ftz")
      ->capture_default_str();
  cmd->add_option("-r,--rounding", o->rounding, "Override the rounding: rne, rtz or sr")
      ->check(CLI::IsMember({"rne", "rtz", "sr"}, CLI::ignore_case));
  cmd->add_option("--random", o->random, "Random word for stochastic rounding, added to the 32 bits below the kept LSB")
      ->capture_default_str();
  cmd->add_flag("--json", o->json, "One JSON object per value (keys input_bits, code, decoded_bits, ...)");
  cmd->add_option("values", o->values, "Decimal values (1.5, -3e-5, inf, nan) or FP32 bits (0x3fc00000)")->required();
  cmd->callback([o] { run(*o); });
}
VAPR_REGISTER_COMMAND(20, add_convert_command);

}  // namespace vapr::cli
