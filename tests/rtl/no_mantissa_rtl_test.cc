// The no-mantissa RTL units (vapr_encode_m0, vapr_decode_m0 in vapr_verif_m0_top) against
// vapr::core, bit for bit: every code decoded; encode on the boundary set, on every FP32 tie
// point (fraction exactly one half, both neighbours) of every exponent and sign, and on random
// words for the stochastic slots. The tie set also runs against the rule the first round had
// (ties always up), which must disagree, so the check sees the bug it exists for.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <random>
#include <vector>

#include "vapr/core/convert.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "tests/support/mismatch_tally.h"
#include "vapr/rtl/models.h"
#include "vapr/verify/checks.h"

namespace vapr::rtl {
namespace {

// The first round's EkM0 behaviour: with M = 0 the kept LSB is the hidden bit, always 1.
struct TiesAlwaysUp {
  static constexpr bool round_up_on_tie(bool) { return true; }
};

// Every FP32 value whose fraction is one half (a tie of every EkM0 format in its binade), and
// its two neighbours, for every exponent field 1..254 and both signs.
std::vector<uint32_t> tie_inputs() {
  std::vector<uint32_t> out;
  for (uint32_t sign : {0u, 0x80000000u})
    for (uint32_t e = 1; e < 255; ++e)
      for (uint32_t frac : {0x3FFFFFu, 0x400000u, 0x400001u, 0u}) out.push_back(sign | (e << 23) | frac);
  return out;
}

using Tally = test::MismatchTally;

TEST(NoMantissaRtl, SlotsCoverE1M0ToE7M0AndTheOptions) {
  NoMantissaModel model;
  for (int e = 1; e <= 7; ++e) EXPECT_GE(model.slot_of(core::parse_format(fmt::format("E{}M0", e))), 0) << e;
  int sr = 0, rtz = 0, ftz = 0, nanonly = 0, nosat = 0;
  for (const core::FpFormat& f : model.slots()) {
    EXPECT_TRUE(f.is_valid()) << core::format_name(f);
    EXPECT_EQ(f.man_bits, 0) << core::format_name(f);
    sr += f.rounding == core::Rounding::kStochastic;
    rtz += f.rounding == core::Rounding::kTowardZero;
    ftz += f.subnormals == core::Subnormals::kFlush;
    nanonly += f.specials == core::Specials::kNanOnly;
    nosat += f.overflow == core::Overflow::kInfOrNan;
  }
  EXPECT_GE(sr, 2);
  EXPECT_GE(rtz, 2);
  EXPECT_GE(ftz, 1);
  EXPECT_GE(nanonly, 2);
  EXPECT_GE(nosat, 2);
  EXPECT_EQ(FixedModel().slot_of(core::parse_format("E3M0")), -1);  // M = 0 lives here only
}

TEST(NoMantissaRtl, DecodeEveryCodeMatchesCore) {
  NoMantissaModel model;
  const size_t slots = model.slots().size();
  constexpr size_t kCodes = 256;  // E7M0 has 2^8 codes; narrower slots read their low bits
  std::vector<uint32_t> codes(kCodes), out(slots * kCodes);
  for (size_t c = 0; c < kCodes; ++c) codes[c] = static_cast<uint32_t>(c);
  model.decode(codes.data(), kCodes, out.data(), kCodes);
  for (size_t s = 0; s < slots; ++s) {
    const core::FpFormat& f = model.slots()[s];
    Tally t;
    for (uint32_t c = 0; c < (1u << f.width()); ++c)
      if (out[s * kCodes + c] != core::fpn_to_fp32(c, f)) t.add(c, out[s * kCodes + c], core::fpn_to_fp32(c, f));
    EXPECT_EQ(t.mismatches, 0u) << core::format_name(f) << t.examples;
  }
}

// Encodes `in` (with random words) through every slot and compares with vapr::core exactly.
void expect_encode_matches_core(const std::vector<uint32_t>& in, const std::vector<uint32_t>& random) {
  NoMantissaModel model;
  const size_t slots = model.slots().size(), n = in.size();
  std::vector<uint32_t> out(slots * n);
  model.encode(in.data(), random.data(), n, out.data(), n);
  for (size_t s = 0; s < slots; ++s) {
    const core::FpFormat& f = model.slots()[s];
    Tally t;
    for (size_t i = 0; i < n; ++i) {
      const uint32_t want = core::fp32_to_fpn(in[i], f, random[i]);
      if (out[s * n + i] != want) t.add(in[i], out[s * n + i], want);
    }
    EXPECT_EQ(t.mismatches, 0u) << core::format_name(f) << t.examples;
  }
}

TEST(NoMantissaRtl, EncodeBoundarySetMatchesCore) {
  const std::vector<uint32_t> in = verify::boundary_inputs();
  std::vector<uint32_t> random(in.size());
  std::mt19937 rng(5);
  for (uint32_t& r : random) r = rng();
  expect_encode_matches_core(in, random);
}

TEST(NoMantissaRtl, EncodeEveryTiePointMatchesCoreAndNotTiesAlwaysUp) {
  const std::vector<uint32_t> in = tie_inputs();
  const std::vector<uint32_t> random(in.size(), 0x80000000u);
  expect_encode_matches_core(in, random);

  NoMantissaModel model;
  const size_t slots = model.slots().size(), n = in.size();
  std::vector<uint32_t> out(slots * n);
  model.encode(in.data(), random.data(), n, out.data(), n);
  const int e3m0 = model.slot_of(core::parse_format("E3M0"));
  ASSERT_GE(e3m0, 0);
  const core::FpFormat f = model.slots()[static_cast<size_t>(e3m0)];
  uint64_t differs_from_bug = 0;
  for (size_t i = 0; i < n; ++i)
    differs_from_bug += out[static_cast<size_t>(e3m0) * n + i] != core::fp32_to_fpn<TiesAlwaysUp>(in[i], f);
  EXPECT_GT(differs_from_bug, 0u);
  // The reproduction: 3 lies halfway between 2 (code 0x2) and 4 (code 0x3) in E2M0.
  const uint32_t three = 0x40400000u, zero_random = 0;
  uint32_t code[64] = {};
  model.encode(&three, &zero_random, 1, code, 1);
  EXPECT_EQ(code[model.slot_of(core::parse_format("E2M0"))], 0x2u);
}

TEST(NoMantissaRtl, BatchEncoderRoutesMZeroFormatsHere) {
  const core::FpFormat f = core::parse_format("E5M0");
  const std::vector<uint32_t> in = tie_inputs();
  std::vector<uint32_t> got(in.size());
  fixed_rtl_encoder(f)()->encode(in.data(), got.data(), in.size());
  for (size_t i = 0; i < in.size(); ++i) EXPECT_EQ(got[i], core::fp32_to_fpn(in[i], f)) << fmt::format("{:08x}", in[i]);
  EXPECT_THROW(fixed_rtl_encoder(core::parse_format("E4M0:rtz"))(), vapr::Error);
}

}  // namespace
}  // namespace vapr::rtl
