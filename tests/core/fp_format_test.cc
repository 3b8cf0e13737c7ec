// FpFormat: limits, derived properties of the presets (from their standards' tables).
#include "vapr/core/fp_format.h"

#include <gtest/gtest.h>

#include <limits>

#include "vapr/core/catalog.h"
#include "vapr/core/convert.h"

namespace vapr::core {
namespace {

float max_finite(const FpFormat& f) { return decode(f.max_finite_magnitude(), f); }

TEST(FpFormat, PresetMaxFiniteMatchesStandards) {
  EXPECT_EQ(max_finite(kE4M3Fn), 448.0f);  // OCP FP8 E4M3
  EXPECT_EQ(max_finite(kE5M2), 57344.0f);  // OCP FP8 E5M2
  EXPECT_EQ(max_finite(kE3M2Fn), 28.0f);   // OCP MX FP6 E3M2
  EXPECT_EQ(max_finite(kE2M3Fn), 7.5f);    // OCP MX FP6 E2M3
  EXPECT_EQ(max_finite(kE2M1Fn), 6.0f);    // OCP MX FP4 E2M1
  EXPECT_EQ(max_finite(kFp16), 65504.0f);  // IEEE binary16
  EXPECT_EQ(max_finite(kBf16), 3.38953139e38f);
  EXPECT_EQ(max_finite(kFp32), std::numeric_limits<float>::max());
}

TEST(FpFormat, PresetMinimaMatchStandards) {
  EXPECT_EQ(decode(1u, kE4M3Fn), 0x1p-9f);
  EXPECT_EQ(decode(1u << 3, kE4M3Fn), 0x1p-6f);
  EXPECT_EQ(decode(1u, kE5M2), 0x1p-16f);
  EXPECT_EQ(decode(1u, kE2M1Fn), 0.5f);
  EXPECT_EQ(decode(1u, kFp16), 0x1p-24f);
  EXPECT_EQ(decode(1u, kBf16), 0x1p-133f);
  EXPECT_EQ(decode(1u, kFp32), std::numeric_limits<float>::denorm_min());
}

TEST(FpFormat, BiasWidthAndLanes) {
  EXPECT_EQ(kE4M3Fn.bias(), 7);
  EXPECT_EQ(kE5M2.bias(), 15);
  EXPECT_EQ(kE2M1Fn.bias(), 1);
  const int expected_lanes[][2] = {{4, 8}, {5, 6}, {6, 5}, {8, 4}, {10, 3}, {16, 2}, {32, 1}};
  for (const NamedFormat& n : kCatalog) {
    for (const auto& [width, lanes] : expected_lanes) {
      if (n.format.width() == width) {
        EXPECT_EQ(n.format.values_per_word(), lanes) << n.name;
      }
    }
  }
}

TEST(FpFormat, CatalogIsValidAndComplete) {
  int widths[33] = {};
  for (const NamedFormat& n : kCatalog) {
    EXPECT_TRUE(n.format.is_valid()) << n.name << ": " << n.format.invalid_reason();
    EXPECT_EQ(n.format.rounding, Rounding::kNearestEven);
    EXPECT_EQ(n.format.subnormals, Subnormals::kKeep);
    if (!n.format.is_fp32()) {
      EXPECT_EQ(n.format.overflow, Overflow::kSaturate) << n.name;
    }
    ++widths[n.format.width()];
  }
  EXPECT_EQ(widths[4], 1);
  EXPECT_EQ(widths[5], 2);
  EXPECT_EQ(widths[6], 3);
  EXPECT_EQ(widths[8], 5);
  EXPECT_EQ(widths[10], 7);
  EXPECT_EQ(widths[16], 2);
  EXPECT_EQ(widths[32], 1);
  for (const NamedFormat& n : kPresets) EXPECT_TRUE(n.format.is_valid()) << n.name;
}

TEST(FpFormat, InvalidCombinationsAreRejected) {
  FpFormat f = kE4M3Fn;
  f.exp_bits = 9;
  EXPECT_STREQ(f.invalid_reason(), "exponent bits E must be in 1..8");
  f = kE4M3Fn;
  f.man_bits = 24;
  EXPECT_STREQ(f.invalid_reason(), "mantissa bits M must be in 0..23");
  f = default_format_for(1, 2);
  f.specials = Specials::kIeee;
  EXPECT_NE(f.invalid_reason(), nullptr);
  f = default_format_for(7, 2);
  f.overflow = Overflow::kInfOrNan;
  EXPECT_STREQ(f.invalid_reason(), "a finite format has no Inf or NaN: overflow must saturate");
  f = default_format_for(8, 3);
  f.specials = Specials::kFinite;
  EXPECT_NE(f.invalid_reason(), nullptr);
}

}  // namespace
}  // namespace vapr::core
