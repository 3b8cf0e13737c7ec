// The oracle itself: checked against a plain brute-force scan, and its monotone cursor
// against its bisection.
#include "vapr/verify/oracle.h"

#include <gtest/gtest.h>

#include <random>

#include "vapr/core/catalog.h"
#include "vapr/core/format_name.h"

namespace vapr::verify {
namespace {

std::vector<core::FpFormat> oracle_formats() {
  std::vector<core::FpFormat> out;
  for (const auto& n : core::kCatalog)
    if (n.format.width() <= 10) out.push_back(n.format);
  for (const char* name : {"e4m3fn:nosat", "e5m2:nosat", "e2m1fn:rtz", "E3M4:rtz", "e4m3fn:ftz", "E3M3:ieee:nosat",
                           "E2M2:nanonly:nosat", "E1M0", "E1M2:nanonly"})
    out.push_back(core::parse_format(name));
  return out;
}

TEST(FormatOracle, AgreesWithBruteForceScan) {
  std::mt19937 rng(99);
  for (const core::FpFormat& f : oracle_formats()) {
    const FormatOracle oracle(f);
    for (int i = 0; i < 20000; ++i) {
      // Random FP32 values concentrated around the format's range.
      uint32_t bits = rng();
      if (i % 2) bits = (bits & 0x80FFFFFFu) | ((100u + rng() % 60u) << 23);
      ASSERT_EQ(oracle.encode(bits), oracle.encode_by_scan(bits))
          << core::format_name(f) << " input " << std::hex << bits;
    }
  }
}

TEST(FormatOracle, MonotoneCursorAgreesWithBisection) {
  const FormatOracle oracle(core::kE5M2);
  size_t cursor = 0;
  for (uint32_t bits = 0x30000000u; bits < 0x48000000u; bits += 997) {
    ASSERT_EQ(oracle.encode_monotone(bits, cursor), oracle.encode(bits)) << std::hex << bits;
  }
}

TEST(FormatOracle, DecodesFromTheDefinition) {
  const FormatOracle e4m3(core::kE4M3Fn);
  EXPECT_EQ(e4m3.decode(0x7E), 448.0);
  EXPECT_TRUE(e4m3.is_nan_code(0x7F));
  EXPECT_TRUE(e4m3.is_nan_code(0xFF));
  EXPECT_FALSE(e4m3.is_nan_code(0x78));  // 256: E4M3 has no Inf
  EXPECT_EQ(e4m3.decode(0x01), 1.0 / 512);
  const FormatOracle e2m1(core::kE2M1Fn);
  EXPECT_EQ(e2m1.table_size(), 8u);
  EXPECT_EQ(e2m1.decode(0xF), -6.0);
}

TEST(FormatOracle, RejectsWhatItCannotAnswer) {
  EXPECT_THROW(FormatOracle(core::parse_format("fp16:sr")), std::invalid_argument);
  EXPECT_THROW(FormatOracle(core::parse_format("E8M10")), std::invalid_argument);
}

}  // namespace
}  // namespace vapr::verify
