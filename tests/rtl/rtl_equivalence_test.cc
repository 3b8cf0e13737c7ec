// The Verilated RTL units against vapr::core, bit for bit, for every format the fixed top
// holds (presets, catalog, the referenced option variants, and rtz/ftz/stochastic variants):
// decode of every code, encode on the 2^22-input boundary set (stochastic slots with random
// words), pack/unpack round trips on random arrays, and vapr_cast_multi against the fixed
// unit of each format. Also: the RTL tables cover everything vapr::verify verifies, and the
// comparison fails on a wrong reference (so it is not vacuous).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstring>
#include <random>
#include <vector>

#include "vapr/core/convert.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/pack.h"
#include "tests/support/mismatch_tally.h"
#include "vapr/rtl/models.h"
#include "vapr/verify/checks.h"

namespace vapr::rtl {
namespace {

const std::vector<uint32_t>& inputs() {
  static const std::vector<uint32_t> set = verify::boundary_inputs();
  return set;
}

// A deterministic random word per input index, for stochastic rounding.
uint32_t random_word(size_t i) {
  uint64_t z = (i + 1) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return static_cast<uint32_t>(z ^ (z >> 31));
}

const std::vector<uint32_t>& random_words() {
  static const std::vector<uint32_t> words = [] {
    std::vector<uint32_t> w(inputs().size());
    for (size_t i = 0; i < w.size(); ++i) w[i] = random_word(i);
    return w;
  }();
  return words;
}

// Encodes the boundary set once through every fixed slot: codes[slot * n + i].
struct FixedEncodings {
  std::vector<core::FpFormat> slots;
  std::vector<uint32_t> codes;
};
const FixedEncodings& fixed_encodings() {
  static const FixedEncodings e = [] {
    FixedModel model;
    FixedEncodings out;
    out.slots = model.slots();
    const size_t n = inputs().size();
    out.codes.resize(out.slots.size() * n);
    model.encode(inputs().data(), random_words().data(), n, out.codes.data(), n);
    return out;
  }();
  return e;
}

using Tally = test::MismatchTally;

TEST(RtlTables, CoverEveryVerifiedFormat) {
  FixedModel fixed;
  MultiModel multi;
  EXPECT_GE(fixed.slots().size(), 40u);
  EXPECT_EQ(multi.table().size(), 31u);
  for (const verify::VerifiedFormat& v : verify::formats_to_verify()) {
    EXPECT_GE(fixed.slot_of(v.format), 0) << v.label;
    EXPECT_TRUE(multi.select_for(v.format).has_value()) << v.label;
  }
  for (const core::FpFormat& f : fixed.slots()) {
    EXPECT_TRUE(f.is_valid()) << core::format_name(f);
    EXPECT_TRUE(multi.select_for(f).has_value()) << core::format_name(f);
  }
  // Stochastic, round-toward-zero and flush slots exist for the option logic.
  int sr = 0, rtz = 0, ftz = 0;
  for (const core::FpFormat& f : fixed.slots()) {
    sr += f.rounding == core::Rounding::kStochastic;
    rtz += f.rounding == core::Rounding::kTowardZero;
    ftz += f.subnormals == core::Subnormals::kFlush;
  }
  EXPECT_GE(sr, 5);
  EXPECT_GE(rtz, 5);
  EXPECT_GE(ftz, 4);
}

TEST(FixedRtl, DecodeEveryCodeMatchesCore) {
  FixedModel model;
  const size_t slots = model.slots().size();
  // Every code of the widest <= 16-bit format; narrower slots see each of their codes too.
  constexpr size_t kCodes = size_t{1} << 16;
  std::vector<uint32_t> codes(kCodes);
  for (size_t c = 0; c < kCodes; ++c) codes[c] = static_cast<uint32_t>(c);
  std::vector<uint32_t> out(slots * kCodes);
  model.decode(codes.data(), kCodes, out.data(), kCodes);
  for (size_t s = 0; s < slots; ++s) {
    const core::FpFormat& f = model.slots()[s];
    if (f.width() > 16) continue;
    Tally t;
    for (uint32_t c = 0; c < (1u << f.width()); ++c) {
      const uint32_t want = core::fpn_to_fp32(c, f);
      if (out[s * kCodes + c] != want) t.add(c, out[s * kCodes + c], want);
    }
    EXPECT_EQ(t.mismatches, 0u) << core::format_name(f) << t.examples;
  }
}

TEST(FixedRtl, DecodeWideFormatsOnBoundarySet) {
  // fp32 (E8M23) has 2^32 codes: every 4th code of the boundary set stands in.
  FixedModel model;
  const size_t slots = model.slots().size();
  std::vector<uint32_t> codes;
  for (size_t i = 0; i < inputs().size(); i += 4) codes.push_back(inputs()[i]);
  const size_t n = codes.size();
  std::vector<uint32_t> out(slots * n);
  model.decode(codes.data(), n, out.data(), n);
  int checked = 0;
  for (size_t s = 0; s < slots; ++s) {
    const core::FpFormat& f = model.slots()[s];
    if (f.width() <= 16) continue;
    ++checked;
    Tally t;
    for (size_t i = 0; i < n; ++i) {
      const uint32_t want = core::fpn_to_fp32(codes[i], f);
      if (out[s * n + i] != want) t.add(codes[i], out[s * n + i], want);
    }
    EXPECT_EQ(t.mismatches, 0u) << core::format_name(f) << t.examples;
  }
  EXPECT_GE(checked, 1);
}

TEST(FixedRtl, EncodeBoundarySetMatchesCore) {
  const FixedEncodings& e = fixed_encodings();
  const size_t n = inputs().size();
  for (size_t s = 0; s < e.slots.size(); ++s) {
    const core::FpFormat& f = e.slots[s];
    Tally t;
    for (size_t i = 0; i < n; ++i) {
      const uint32_t want = core::fp32_to_fpn(inputs()[i], f, random_words()[i]);
      const uint32_t got = e.codes[s * n + i];
      if (!verify::same_result(got, want, f)) t.add(inputs()[i], got, want);
    }
    EXPECT_EQ(t.mismatches, 0u) << core::format_name(f) << t.examples;
  }
}

TEST(FixedRtl, EncodeIsExactEvenForNans) {
  // same_result lets NaN codes differ; the RTL and vapr::core must in fact agree on the code.
  const FixedEncodings& e = fixed_encodings();
  const size_t n = inputs().size();
  for (size_t s = 0; s < e.slots.size(); ++s) {
    const core::FpFormat& f = e.slots[s];
    Tally t;
    for (size_t i = 0; i < n; ++i) {
      const uint32_t want = core::fp32_to_fpn(inputs()[i], f, random_words()[i]);
      if (e.codes[s * n + i] != want) t.add(inputs()[i], e.codes[s * n + i], want);
    }
    EXPECT_EQ(t.mismatches, 0u) << core::format_name(f) << t.examples;
  }
}

TEST(FixedRtl, StochasticRoundingUsesTheRandomWord) {
  // The same inputs with other random words give other codes (as vapr::core says), so the RTL
  // really consumes rand_i; and with the words' complement every inexact input moves.
  FixedModel model;
  const size_t slots = model.slots().size();
  constexpr size_t kN = 1 << 14;
  std::vector<uint32_t> in(kN), rnd(kN), out(slots * kN);
  std::mt19937 rng(7);
  for (size_t i = 0; i < kN; ++i) {
    in[i] = rng();
    rnd[i] = rng();
  }
  model.encode(in.data(), rnd.data(), kN, out.data(), kN);
  int stochastic = 0;
  for (size_t s = 0; s < slots; ++s) {
    const core::FpFormat& f = model.slots()[s];
    if (f.rounding != core::Rounding::kStochastic) continue;
    ++stochastic;
    core::FpFormat rne = f;
    rne.rounding = core::Rounding::kNearestEven;
    size_t differs_from_rne = 0;
    Tally t;
    for (size_t i = 0; i < kN; ++i) {
      const uint32_t want = core::fp32_to_fpn(in[i], f, rnd[i]);
      if (out[s * kN + i] != want) t.add(in[i], out[s * kN + i], want);
      differs_from_rne += out[s * kN + i] != core::fp32_to_fpn(in[i], rne);
    }
    EXPECT_EQ(t.mismatches, 0u) << core::format_name(f) << t.examples;
    EXPECT_GT(differs_from_rne, 0u) << core::format_name(f);
  }
  EXPECT_GE(stochastic, 5);
}

TEST(FixedRtl, PackUnpackRoundTripsMatchCorePack) {
  FixedModel model;
  const size_t slots = model.slots().size();
  constexpr size_t kValues = 4096;
  std::mt19937 rng(11);
  std::normal_distribution<float> normal(0.0f, 4.0f);
  std::vector<float> values(kValues);
  std::vector<uint32_t> random(kValues);
  for (size_t i = 0; i < kValues; ++i) {
    values[i] = (i % 7 == 0) ? static_cast<float>(rng()) : normal(rng);  // some overflow
    random[i] = rng();
  }
  std::vector<uint32_t> words(slots), lanes(slots * FixedModel::kPackLanes);
  for (size_t s = 0; s < slots; ++s) {
    const core::FpFormat& f = model.slots()[s];
    const size_t k = static_cast<size_t>(f.values_per_word());
    std::vector<uint32_t> want_words(core::packed_word_count(kValues, f));
    core::encode_packed(values.data(), kValues, f, random.data(), want_words.data());
    std::vector<float> want_values(kValues);
    core::decode_packed(want_words.data(), kValues, f, want_values.data());
    uint64_t bad_words = 0, bad_values = 0;
    for (size_t w = 0; w < want_words.size(); ++w) {
      uint32_t in8[FixedModel::kPackLanes] = {}, rnd8[FixedModel::kPackLanes] = {};
      for (size_t l = 0; l < k && w * k + l < kValues; ++l) {
        std::memcpy(&in8[l], &values[w * k + l], 4);
        rnd8[l] = random[w * k + l];
      }
      const size_t used = std::min(k, kValues - w * k);
      // A partial last word: the RTL packs zeros (+0 encodes to code 0) in the unused lanes.
      model.pack(in8, rnd8, words.data());
      bad_words += words[s] != want_words[w];
      model.unpack(want_words[w], lanes.data());
      for (size_t l = 0; l < used; ++l) {
        uint32_t want_bits;
        std::memcpy(&want_bits, &want_values[w * k + l], 4);
        bad_values += lanes[s * FixedModel::kPackLanes + l] != want_bits;
      }
      for (size_t l = k; l < FixedModel::kPackLanes; ++l) bad_values += lanes[s * FixedModel::kPackLanes + l] != 0;
    }
    EXPECT_EQ(bad_words, 0u) << core::format_name(f) << " pack";
    EXPECT_EQ(bad_values, 0u) << core::format_name(f) << " unpack";
  }
}

TEST(MultiRtl, EqualsTheFixedUnitOfEveryFormat) {
  const FixedEncodings& e = fixed_encodings();
  MultiModel multi;
  const size_t n = inputs().size();
  std::vector<uint32_t> got(n);
  for (size_t s = 0; s < e.slots.size(); ++s) {
    const core::FpFormat& f = e.slots[s];
    const auto select = multi.select_for(f);
    ASSERT_TRUE(select.has_value()) << core::format_name(f);
    multi.encode(*select, inputs().data(), random_words().data(), got.data(), n);
    Tally t;
    for (size_t i = 0; i < n; ++i)
      if (got[i] != e.codes[s * n + i]) t.add(inputs()[i], got[i], e.codes[s * n + i]);
    EXPECT_EQ(t.mismatches, 0u) << core::format_name(f) << t.examples;
  }
}

TEST(MultiRtl, DecodeMatchesCore) {
  MultiModel multi;
  for (const core::FpFormat& f : multi.table()) {
    const auto select = multi.select_for(f);
    ASSERT_TRUE(select.has_value());
    const bool every_code = f.width() <= 16;
    std::vector<uint32_t> codes;
    if (every_code) {
      for (uint32_t c = 0; c < (1u << f.width()); ++c) codes.push_back(c);
    } else {
      codes = inputs();
    }
    std::vector<uint32_t> got(codes.size());
    multi.decode(*select, codes.data(), got.data(), codes.size());
    Tally t;
    for (size_t i = 0; i < codes.size(); ++i) {
      const uint32_t want = core::fpn_to_fp32(codes[i], f);
      if (got[i] != want) t.add(codes[i], got[i], want);
    }
    EXPECT_EQ(t.mismatches, 0u) << core::format_name(f) << t.examples;
  }
}

TEST(MultiRtl, FormatOutsideTheTableGivesZero) {
  MultiModel multi;
  const uint32_t one = 0x3F800000u;
  uint32_t out = 123;
  multi.encode({31, 0, false}, &one, nullptr, &out, 1);
  EXPECT_EQ(out, 0u);
  multi.encode({static_cast<int>(multi.select_for(core::parse_format("e4m3fn"))->fmt_sel), 0, false}, &one, nullptr,
               &out, 1);
  EXPECT_EQ(out, core::fp32_to_fpn(one, core::parse_format("e4m3fn")));
}

TEST(RtlHarness, BatchEncoderAdaptersAgreeWithCoreAndCatchAWrongReference) {
  const core::FpFormat f = core::parse_format("e5m2");
  std::vector<uint32_t> sample;
  for (size_t i = 0; i < inputs().size(); i += 16) sample.push_back(inputs()[i]);
  for (const verify::EncoderFactory& factory : {fixed_rtl_encoder(f), multi_rtl_encoder(f)}) {
    std::vector<uint32_t> got(sample.size());
    factory()->encode(sample.data(), got.data(), sample.size());
    uint64_t vs_core = 0, vs_wrong = 0;
    core::FpFormat wrong = f;
    wrong.rounding = core::Rounding::kTowardZero;
    for (size_t i = 0; i < sample.size(); ++i) {
      vs_core += !verify::same_result(got[i], core::fp32_to_fpn(sample[i], f), f);
      vs_wrong += !verify::same_result(got[i], core::fp32_to_fpn(sample[i], wrong), f);
    }
    EXPECT_EQ(vs_core, 0u);
    EXPECT_GT(vs_wrong, 1000u);
  }
  EXPECT_THROW(fixed_rtl_encoder(core::parse_format("e3m4:rtz"))(), vapr::Error);
}

}  // namespace
}  // namespace vapr::rtl
