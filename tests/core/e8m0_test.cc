// E8M0, the MX scale type: every code against ml_dtypes, conversions against ml_dtypes
// (nearest) and CUDA's host functions (toward zero, up), and the rules e8m0.h states.
#include "vapr/core/e8m0.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "tests/core/block_reference.h"

namespace vapr::core {
namespace {

float as_float(uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

TEST(E8M0, DecodeOfEveryCodeMatchesMlDtypes) {
  const auto& ref = testing::block_reference().e8m0_decode;
  ASSERT_EQ(ref.size(), 256u);
  for (const auto& [code, fp32] : ref) {
    if (code == kE8M0Nan) {
      EXPECT_TRUE(std::isnan(as_float(e8m0_to_fp32(code))));
      EXPECT_TRUE(std::isnan(as_float(fp32)));
    } else {
      EXPECT_EQ(e8m0_to_fp32(code), fp32) << "code " << code;
      // independent of both: the value is 2^(code - 127)
      EXPECT_EQ(as_float(e8m0_to_fp32(code)), std::ldexp(1.0f, static_cast<int>(code) - 127));
    }
  }
}

TEST(E8M0, NearestMatchesMlDtypes) {
  const auto& ref = testing::block_reference().e8m0_nearest;
  ASSERT_GT(ref.size(), 1000u);
  size_t ties = 0;
  for (const auto& [bits, code] : ref) {
    EXPECT_EQ(fp32_to_e8m0(bits, E8M0Rounding::kNearestUp), code) << std::hex << bits;
    ties += (bits & 0x7FFFFFu) == 0x400000u;
  }
  EXPECT_GT(ties, 200u);  // the tie 1.5 * 2^k is there for every normal exponent
}

TEST(E8M0, TowardZeroAndUpMatchCudaHostConversions) {
  const auto& ref = testing::block_reference().e8m0_cuda;
  ASSERT_GT(ref.size(), 1000u);
  size_t compared = 0;
  for (const auto& row : ref) {
    const uint32_t bits = row[0];
    // CUDA takes |x| and maps zero to 2^-127; vapr gives NaN for both (e8m0.h): positive only.
    if ((bits >> 31) != 0 || (bits & 0x7FFFFFFFu) == 0) continue;
    EXPECT_EQ(fp32_to_e8m0(bits, E8M0Rounding::kTowardZero, false), row[1]) << std::hex << bits;
    EXPECT_EQ(fp32_to_e8m0(bits, E8M0Rounding::kTowardZero, true), row[2]) << std::hex << bits;
    EXPECT_EQ(fp32_to_e8m0(bits, E8M0Rounding::kUp, false), row[3]) << std::hex << bits;
    EXPECT_EQ(fp32_to_e8m0(bits, E8M0Rounding::kUp, true), row[4]) << std::hex << bits;
    ++compared;
  }
  EXPECT_GT(compared, 1000u);
}

TEST(E8M0, ExponentsClampAndNanIsTheOnlySpecial) {
  EXPECT_EQ(e8m0_from_exponent(0), 127u);
  EXPECT_EQ(e8m0_from_exponent(-127), 0u);
  EXPECT_EQ(e8m0_from_exponent(-200), 0u);
  EXPECT_EQ(e8m0_from_exponent(127), 254u);
  EXPECT_EQ(e8m0_from_exponent(128), 254u);  // never the NaN code
  EXPECT_EQ(e8m0_exponent(0), -127);
  EXPECT_EQ(e8m0_exponent(254), 127);
  EXPECT_TRUE(e8m0_is_nan(0xFF));
  for (uint32_t c = 0; c < 255; ++c) EXPECT_FALSE(e8m0_is_nan(c)) << c;
  EXPECT_EQ(e8m0_to_fp32(0), 0x00400000u);  // 2^-127 is an FP32 subnormal
}

TEST(E8M0, ZeroNegativeAndNonFiniteInputs) {
  for (E8M0Rounding r : {E8M0Rounding::kTowardZero, E8M0Rounding::kUp, E8M0Rounding::kNearestUp}) {
    EXPECT_EQ(fp32_to_e8m0(0x00000000u, r), kE8M0Nan);  // no zero
    EXPECT_EQ(fp32_to_e8m0(0x80000000u, r), kE8M0Nan);  // no sign
    EXPECT_EQ(fp32_to_e8m0(0xBF800000u, r), kE8M0Nan);  // -1
    EXPECT_EQ(fp32_to_e8m0(0x7FC00000u, r, true), kE8M0Nan);
    EXPECT_EQ(fp32_to_e8m0(0x7F800000u, r), kE8M0Nan);
    EXPECT_EQ(fp32_to_e8m0(0x7F800000u, r, true), 0xFEu);
    EXPECT_EQ(fp32_to_e8m0(0x00000001u, r), 0u);  // 2^-149: below the range -> 2^-127
  }
  EXPECT_EQ(fp32_to_e8m0(0x3FC00000u, E8M0Rounding::kNearestUp), 128u);  // 1.5: tie up
  EXPECT_EQ(fp32_to_e8m0(0x3FBFFFFFu, E8M0Rounding::kNearestUp), 127u);
  EXPECT_EQ(fp32_to_e8m0(0x3FFFFFFFu, E8M0Rounding::kTowardZero), 127u);
  EXPECT_EQ(fp32_to_e8m0(0x3F800001u, E8M0Rounding::kUp), 128u);
  EXPECT_EQ(fp32_to_e8m0(0x7F400000u, E8M0Rounding::kNearestUp), kE8M0Nan);  // 1.5 * 2^127
}

}  // namespace
}  // namespace vapr::core
