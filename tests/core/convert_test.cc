// Corner cases of encode/decode, written from the standards and DESIGN.md, plus the rules this
// library defines (stochastic rounding bits, flush after rounding, NaN into finite formats).
// The bulk comparison against independent references is in tests/verify.
#include "vapr/core/convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "vapr/core/catalog.h"
#include "vapr/core/format_name.h"

namespace vapr::core {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
const float kNaN = std::numeric_limits<float>::quiet_NaN();

uint32_t enc(float x, const char* format) { return encode(x, parse_format(format)); }

TEST(Encode, SignedZeros) {
  for (const NamedFormat& n : kCatalog) {
    EXPECT_EQ(encode(0.0f, n.format), 0u) << n.name;
    EXPECT_EQ(encode(-0.0f, n.format), n.format.sign_mask()) << n.name;
    EXPECT_TRUE(std::signbit(decode(n.format.sign_mask(), n.format))) << n.name;
  }
}

TEST(Encode, E4M3FnKnownCodes) {
  EXPECT_EQ(enc(1.0f, "e4m3fn"), 0x38u);
  EXPECT_EQ(enc(-2.0f, "e4m3fn"), 0xC0u);
  EXPECT_EQ(enc(448.0f, "e4m3fn"), 0x7Eu);
  EXPECT_EQ(enc(1e6f, "e4m3fn"), 0x7Eu);  // saturates
  EXPECT_EQ(enc(kInf, "e4m3fn"), 0x7Eu);  // SATFINITE: Inf -> max
  EXPECT_EQ(enc(-kInf, "e4m3fn"), 0xFEu);
  EXPECT_EQ(enc(464.0f, "e4m3fn:nosat"), 0x7Eu);     // tie at the threshold: even (448)
  EXPECT_EQ(enc(464.0001f, "e4m3fn:nosat"), 0x7Fu);  // beyond: NaN
  EXPECT_EQ(enc(kInf, "e4m3fn:nosat"), 0x7Fu);       // no Inf: NaN
  EXPECT_EQ(enc(0x1p-9f, "e4m3fn"), 0x01u);          // smallest subnormal
  EXPECT_EQ(enc(0x1p-10f, "e4m3fn"), 0x00u);         // tie between 0 and 2^-9: even (0)
  EXPECT_EQ(enc(0x1.8p-9f, "e4m3fn"), 0x02u);        // tie 1.5 * 2^-9 -> 2 (even)
  EXPECT_EQ(enc(0x1.000002p-10f, "e4m3fn"), 0x01u);  // just above the tie
}

TEST(Encode, Fp16KnownCodes) {
  EXPECT_EQ(enc(65504.0f, "fp16"), 0x7BFFu);
  EXPECT_EQ(enc(65519.996f, "fp16"), 0x7BFFu);  // below max + half ulp
  EXPECT_EQ(enc(65520.0f, "fp16"), 0x7C00u);    // max + half ulp: tie, even is Inf
  EXPECT_EQ(enc(65520.0f, "fp16:sat"), 0x7BFFu);
  EXPECT_EQ(enc(1e9f, "fp16:rtz"), 0x7BFFu);  // toward zero never overflows (IEEE 7.4)
  EXPECT_EQ(enc(kInf, "fp16:rtz"), 0x7C00u);  // but Inf stays Inf
  EXPECT_EQ(enc(0x1p-24f, "fp16"), 0x0001u);
  EXPECT_EQ(enc(0x1p-25f, "fp16"), 0x0000u);
  EXPECT_EQ(enc(1.0f + 0x1p-11f, "fp16"), 0x3C00u);      // tie -> even
  EXPECT_EQ(enc(1.0f + 3 * 0x1p-11f, "fp16"), 0x3C02u);  // tie -> even (up)
}

TEST(Encode, FiniteFormatsSaturateAndMapNaNToPlusMax) {
  EXPECT_EQ(enc(6.0f, "e2m1fn"), 0x7u);
  EXPECT_EQ(enc(100.0f, "e2m1fn"), 0x7u);
  EXPECT_EQ(enc(-kInf, "e2m1fn"), 0xFu);
  EXPECT_EQ(enc(kNaN, "e2m1fn"), 0x7u);
  EXPECT_EQ(enc(-kNaN, "e2m1fn"), 0x7u);  // +max whatever the sign, as CUDA
  EXPECT_EQ(enc(kNaN, "e3m2fn"), 0x1Fu);
}

TEST(Encode, IeeeNaNKeepsSignAndTopPayload) {
  const FpFormat f = kFp16;
  EXPECT_EQ(fp32_to_fpn(0x7FC00000u, f), 0x7E00u);
  EXPECT_EQ(fp32_to_fpn(0xFFC00000u, f), 0xFE00u);
  EXPECT_EQ(fp32_to_fpn(0x7F800001u, f), 0x7E00u);          // signalling NaN is quieted
  EXPECT_EQ(fp32_to_fpn(0x7FA00000u, f), 0x7F00u);          // top payload bit kept
  EXPECT_EQ(fp32_to_fpn(0x7FA00001u, kFp32), 0x7FE00001u);  // FP32: identity but quiet
}

TEST(Encode, Fp32IsIdentityForNonNaN) {
  std::mt19937 rng(7);
  for (int i = 0; i < 100000; ++i) {
    const uint32_t bits = rng();
    if ((bits & 0x7F800000u) == 0x7F800000u && (bits & 0x7FFFFFu)) continue;
    ASSERT_EQ(fp32_to_fpn(bits, kFp32), bits);
    ASSERT_EQ(fpn_to_fp32(bits, kFp32), bits);
  }
}

TEST(Encode, Fp32SubnormalInputsAreExact) {
  const float tiny = std::numeric_limits<float>::denorm_min();
  EXPECT_EQ(encode(tiny, kBf16), 0x0000u);  // 2^-149 < half of bf16's 2^-133
  EXPECT_EQ(encode(0x1p-133f, kBf16), 0x0001u);
  EXPECT_EQ(encode(0x1p-134f, kBf16), 0x0000u);  // tie -> even (0)
  EXPECT_EQ(encode(0x1.8p-134f, kBf16), 0x0001u);
}

TEST(Encode, FlushSubnormalsAfterRounding) {
  // e4m3fn: min normal 2^-6, largest subnormal 7 * 2^-9. A value that rounds up to the min
  // normal survives the flush; one that stays subnormal becomes a signed zero.
  EXPECT_EQ(enc(0x1.fp-7f, "e4m3fn:ftz"), 0x08u);  // 0.0151 rounds up to 2^-6
  EXPECT_EQ(enc(0x1.cp-7f, "e4m3fn:ftz"), 0x00u);  // 7 * 2^-9 stays subnormal: flushed
  EXPECT_EQ(enc(-0x1p-8f, "e4m3fn:ftz"), 0x80u);
  EXPECT_EQ(enc(0x1p-6f, "e4m3fn:ftz"), 0x08u);
}

TEST(Encode, TowardZeroTruncates) {
  EXPECT_EQ(enc(1.99f, "e2m1fn:rtz"), enc(1.5f, "e2m1fn"));
  EXPECT_EQ(enc(-1.99f, "e2m1fn:rtz"), enc(-1.5f, "e2m1fn"));
  EXPECT_EQ(enc(0.49f, "e2m1fn:rtz"), 0u);
}

// With M = 0 the kept bit is the hidden bit, so "even" is the exponent field's parity. Every
// tie between two adjacent finite codes goes to the even one (E2M0 once rounded 3 to 4).
TEST(Encode, NoMantissaFormatsBreakTiesToTheEvenCode) {
  EXPECT_EQ(enc(3.0f, "E2M0"), 0x2u);  // 3 lies between 2 (code 2) and 4 (code 3)
  EXPECT_EQ(enc(6.0f, "E3M0"), 0x6u);  // between 4 (code 5) and 8 (code 6)
  EXPECT_EQ(enc(0.5f, "E2M0"), 0x0u);  // between 0 (code 0) and 1 (code 1)
  for (int e = 2; e <= 7; ++e) {
    // Built char by char: "E" + std::to_string(e) trips a GCC 12 -Wrestrict false positive.
    const std::string name = std::string("E") + static_cast<char>('0' + e) + "M0";
    const FpFormat f = parse_format(name);
    for (uint32_t lo = 0; lo < f.max_finite_magnitude(); ++lo) {
      const double a = decode(lo, f), b = decode(lo + 1, f);
      const float mid = static_cast<float>((a + b) / 2);
      ASSERT_EQ(static_cast<double>(mid), (a + b) / 2) << "midpoint not exact in FP32";
      const uint32_t even = (lo & 1u) == 0 ? lo : lo + 1;
      EXPECT_EQ(encode(mid, f), even) << "E" << e << "M0 tie between codes " << lo << " and " << lo + 1;
      EXPECT_EQ(encode(-mid, f), even | f.sign_mask()) << "E" << e << "M0 negative tie at code " << lo;
    }
  }
}

TEST(Stochastic, ExactBitsFollowTheDocumentedRule) {
  // fp16 at 1.0: kept LSB 2^-10, 13 bits discarded. x = 1 + 2^-10 * (5/8): the discarded
  // field is 101 followed by zeros; W = 0xA0000000. Up iff W + R >= 2^32, i.e. R >= 0x60000000.
  const FpFormat sr = parse_format("fp16:sr");
  const float x = 1.0f + 0x1p-10f * 0.625f;
  EXPECT_EQ(encode(x, sr, 0x5FFFFFFFu), 0x3C00u);
  EXPECT_EQ(encode(x, sr, 0x60000000u), 0x3C01u);
  EXPECT_EQ(encode(x, sr, 0xFFFFFFFFu), 0x3C01u);
  EXPECT_EQ(encode(x, sr, 0u), 0x3C00u);
  // Exact values never move, whatever R.
  EXPECT_EQ(encode(1.5f, sr, 0xFFFFFFFFu), 0x3E00u);
  // Deep below the grid: only the 32-bit window counts, bits further down are ignored.
  const FpFormat e2m1 = parse_format("e2m1fn:sr");
  // 0.25 = half of the smallest subnormal 0.5: W = 0x80000000.
  EXPECT_EQ(encode(0.25f, e2m1, 0x7FFFFFFFu), 0x0u);
  EXPECT_EQ(encode(0.25f, e2m1, 0x80000000u), 0x1u);
  // 2^-40 is 2^-39 of the quantum 0.5: W = 0 (it lies below the window), never rounds up.
  EXPECT_EQ(encode(0x1p-40f, e2m1, 0xFFFFFFFFu), 0x0u);
  // Overflow after a stochastic round-up saturates (catalog formats saturate).
  EXPECT_EQ(encode(5.9f, e2m1, 0xFFFFFFFFu), 0x7u);
}

TEST(Stochastic, IsUnbiasedInExpectation) {
  // E[decode(encode(x, R))] = x for uniform R. With n draws the sample mean's standard error
  // is at most ulp / (2 sqrt(n)); allow 5 standard errors.
  std::mt19937 rng(12345);
  const int n = 200000;
  for (const char* name : {"e2m1fn:sr", "e4m3fn:sr", "e5m2:sr", "e3m4:sr", "fp16:sr", "bf16:sr"}) {
    const FpFormat f = parse_format(name);
    for (float x : {0.3f, 1.1f, -2.7f, 0.013f, 3.3e-3f}) {
      FpFormat up = f;
      up.rounding = Rounding::kTowardZero;
      const uint32_t down_code = encode(x, up);
      const float down = decode(down_code, f);
      const float next = decode(down_code + 1, f);
      const double ulp = std::fabs(static_cast<double>(next) - down);
      double sum = 0;
      for (int i = 0; i < n; ++i) sum += decode(encode(x, f, static_cast<uint32_t>(rng())), f);
      const double mean = sum / n;
      const double tolerance = 5 * ulp / (2 * std::sqrt(static_cast<double>(n)));
      EXPECT_NEAR(mean, x, tolerance) << name << " x=" << x;
    }
  }
}

TEST(Decode, EveryCodeRoundTripsExactly) {
  // decode then encode gives the code back, for every non-NaN code of every catalog format.
  for (const NamedFormat& n : kCatalog) {
    if (n.format.width() > 16) continue;
    for (uint32_t code = 0; code < (1u << n.format.width()); ++code) {
      const float v = decode(code, n.format);
      if (!std::isfinite(v)) continue;  // Inf codes of saturating formats come back as max
      ASSERT_EQ(encode(v, n.format), code) << n.name << " code " << code;
    }
  }
}

}  // namespace
}  // namespace vapr::core
