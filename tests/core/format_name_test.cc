// Format names: the grammar of DESIGN.md, and a table of bad names with their messages.
#include "vapr/core/format_name.h"

#include <gtest/gtest.h>

#include "vapr/core/catalog.h"
#include "vapr/core/error.h"

namespace vapr::core {
namespace {

TEST(FormatName, PresetsAndCatalogParse) {
  for (const NamedFormat& n : kPresets) EXPECT_EQ(parse_format(n.name), n.format) << n.name;
  for (const NamedFormat& n : kCatalog) EXPECT_EQ(parse_format(n.name), n.format) << n.name;
  EXPECT_EQ(parse_format("E4M3"), kE4M3Fn);
  EXPECT_EQ(parse_format("e4M3FN"), kE4M3Fn);
  EXPECT_EQ(parse_format("E8M23"), kFp32);
}

TEST(FormatName, OptionsApplyInOrder) {
  FpFormat f = parse_format("e2m5:rtz:ftz");
  EXPECT_EQ(f.exp_bits, 2);
  EXPECT_EQ(f.man_bits, 5);
  EXPECT_EQ(f.rounding, Rounding::kTowardZero);
  EXPECT_EQ(f.subnormals, Subnormals::kFlush);
  EXPECT_EQ(parse_format("fp16:sat").overflow, Overflow::kSaturate);
  EXPECT_EQ(parse_format("e4m3fn:nosat").overflow, Overflow::kInfOrNan);
  EXPECT_EQ(parse_format("E3M2:SR").rounding, Rounding::kStochastic);
  EXPECT_EQ(parse_format("e5m2:rtz:rne").rounding, Rounding::kNearestEven);
  EXPECT_EQ(parse_format("E3M3:nanonly").specials, Specials::kNanOnly);
}

TEST(FormatName, NamesRoundTrip) {
  const char* names[] = {"e4m3fn", "e4m3fn:nosat", "fp16:sat", "e2m5:rtz:ftz",    "E5M2:sr",           "bf16:ftz",
                         "E3M3",   "E1M0",         "E8M3",     "E3M3:ieee:nosat", "E6M2:nanonly:nosat"};
  for (const char* name : names) {
    const FpFormat f = parse_format(name);
    EXPECT_EQ(parse_format(format_name(f)), f) << name << " -> " << format_name(f);
  }
  EXPECT_EQ(format_name(parse_format("E4M3")), "e4m3fn");
  EXPECT_EQ(format_name(parse_format("fp16:sat")), "E5M10");
  EXPECT_EQ(format_name(parse_format("e2m5:ftz:rtz")), "E2M5:rtz:ftz");
}

struct BadName {
  const char* text;
  const char* message_part;
};

void PrintTo(const BadName& b, std::ostream* os) { *os << '"' << b.text << '"'; }
class BadFormatName : public ::testing::TestWithParam<BadName> {};

TEST_P(BadFormatName, IsRejectedWithAClearMessage) {
  const BadName& bad = GetParam();
  try {
    parse_format(bad.text);
    FAIL() << "accepted '" << bad.text << "'";
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(bad.message_part), std::string::npos) << message;
    EXPECT_NE(message.find("Valid forms"), std::string::npos) << message;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Table, BadFormatName,
    ::testing::Values(
        BadName{"", "unknown format name ''"}, BadName{"fp8", "unknown format name 'fp8'"},
        BadName{"E9M2", "exponent bits E = 9 is outside 1..8"}, BadName{"E0M3", "exponent bits E = 0 is outside 1..8"},
        BadName{"E4M24", "mantissa bits M = 24 is outside 0..23"}, BadName{"E4M", "unknown format name 'e4m'"},
        BadName{"E4M3x", "unknown format name 'e4m3x'"}, BadName{"E-1M3", "exponent bits E = -1 is outside 1..8"},
        BadName{"E4M3:fast", "unknown option 'fast'"}, BadName{"e4m3fn:", "unknown option ''"},
        BadName{"e2m1fn:nosat", "a finite format has no Inf or NaN"},
        BadName{"E8M3:finite", "E = 8 needs ieee specials"},
        BadName{"E1M3:ieee", "ieee specials need E >= 2 and M >= 1"},
        BadName{"E5M0:ieee", "ieee specials need E >= 2 and M >= 1"},
        BadName{"E1M0:nanonly", "nanonly specials need E + M >= 2"}, BadName{"E123M1", "unknown format name 'e123m1'"},
        BadName{"e8m0", "e8m0 is OCP MX's unsigned power-of-two scale type"},
        BadName{"E8M0:ieee", "outside the signed EkMj grammar"},
        BadName{"mxfp4", "unknown format name 'mxfp4' (a block-scaled format"}));

TEST(FormatName, BlockFormatsParse) {
  for (const NamedBlockFormat& n : kBlockFormats) {
    EXPECT_EQ(parse_block_format(n.name), n.format) << n.name;
    EXPECT_EQ(block_format_name(n.format), n.name);
  }
  EXPECT_EQ(parse_block_format("MXFP4E2M1"), kMxfp4);
  EXPECT_EQ(parse_block_format("NvFp4"), kNvfp4);
  EXPECT_EQ(parse_block_format("mxfp6e2m3").element, kE2M3Fn);
  EXPECT_EQ(parse_block_format("mxfp8e5m2").block_size, 32);
  EXPECT_EQ(parse_block_format("nvfp4").block_size, 16);
  BlockFormat odd = kMxfp4;
  odd.block_size = 64;
  EXPECT_EQ(block_format_name(odd), "?");
  EXPECT_EQ(parse_scale_type("E8M0"), ScaleType::kE8M0);
  EXPECT_EQ(parse_scale_type("e4m3fn"), ScaleType::kE4M3);
  EXPECT_EQ(to_string(kNvfp4.scale), "e4m3fn");
  EXPECT_EQ(to_string(kMxfp4.scale), "e8m0");
}

TEST(FormatName, BadBlockFormatNamesNameTheInput) {
  const std::pair<const char*, const char*> bad[] = {
      {"mxfp5", "block format 'mxfp5': unknown name"},
      {"", "block format '': unknown name"},
      {"mxfp4:rtz", "block format 'mxfp4:rtz': unknown name (block formats take no options)"},
      {"e8m0", "(e8m0 is the scale type of the MX formats, not a block format)"},
      {"e4m3fn", "block format 'e4m3fn': unknown name"},
  };
  for (const auto& [text, part] : bad) {
    try {
      parse_block_format(text);
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const ConfigError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(part), std::string::npos) << message;
      EXPECT_NE(message.find("Valid block formats"), std::string::npos) << message;
    }
  }
  try {
    parse_scale_type("e5m2");
    ADD_FAILURE() << "accepted e5m2 as a scale type";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("scale type 'e5m2': unknown"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vapr::core
