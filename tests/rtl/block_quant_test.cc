// vapr_block_quant / vapr_block_dequant (vapr_verif_block_top) against vapr::core's OCP MX
// block conversions (block_convert.h), for every MX element format:
// * decode: every (E8M0 scale, element code) pair;
// * encode at fixed scales: a block's scale is pinned by one anchor element (the largest
//   magnitude of its binade) and the other 31 lanes carry the values under test: every
//   element grid point and rounding midpoint times the scale, +-2 FP32 ulps around each, and
//   a strided sweep of FP32 bit patterns from the anchor down to zero (FP32 subnormals
//   included), at scales from the clamped 2^-127 to the largest an FP32 block reaches, and
//   FP32 subnormals at every small scale, where the RTL normalises them;
// * random blocks (fixed seed) over the whole FP32 range, compared code by code, as packed
//   bytes with core's encode_blocks, and decoded again by the dequantiser;
// * the scale's edge cases, against core and against values worked out from the
//   specification (OCP MX v1.0 section 6.3); a zero-padded block against core's partial block;
// * the handshakes: random stalls lose nothing and keep order; never stalled, one block a
//   cycle at the documented latency; flush empties the units.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <deque>
#include <random>
#include <string>
#include <vector>

#include "vapr/core/block_convert.h"
#include "vapr/core/error.h"
#include "vapr/core/convert.h"
#include "vapr/rtl/block_exhaustive.h"
#include "tests/support/fp32_bits.h"
#include "vapr/rtl/models.h"

namespace vapr::rtl {
namespace {

constexpr int kB = BlockModel::kBlockSize;

std::string unit_name(int unit) {
  for (const core::NamedBlockFormat& f : core::kBlockFormats)
    if (f.format == BlockModel::units()[unit].format) return std::string(f.name);
  return "unit" + std::to_string(unit);
}

using test::bits_of;
using test::float_of;

struct Expected {
  std::vector<uint32_t> codes;
  std::vector<uint32_t> scales;
};

Expected core_encode(const core::FpFormat& element, const std::vector<uint32_t>& values) {
  const size_t blocks = values.size() / kB;
  Expected e{std::vector<uint32_t>(values.size()), std::vector<uint32_t>(blocks)};
  std::vector<float> block(kB);
  for (size_t b = 0; b < blocks; ++b) {
    for (int i = 0; i < kB; ++i) block[i] = float_of(values[kB * b + i]);
    e.scales[b] = core::mx_encode_block(block.data(), kB, element, &e.codes[kB * b]);
  }
  return e;
}

// Compares RTL and core for whole blocks of `values`; returns the number of mismatches and
// reports the first few.
size_t check_encode(BlockModel& model, int unit, const std::vector<uint32_t>& values) {
  const core::FpFormat element = BlockModel::units()[unit].format.element;
  const size_t blocks = values.size() / kB;
  std::vector<uint32_t> codes(values.size()), scales(blocks);
  model.quantize(unit, values.data(), blocks, codes.data(), scales.data());
  const Expected want = core_encode(element, values);
  size_t errors = 0;
  for (size_t b = 0; b < blocks; ++b) {
    if (scales[b] != want.scales[b] && ++errors <= 5)
      ADD_FAILURE() << unit_name(unit) << " block " << b << ": scale " << scales[b] << ", core " << want.scales[b];
    for (int i = 0; i < kB; ++i) {
      const size_t k = kB * b + i;
      if (codes[k] != want.codes[k] && ++errors <= 5)
        ADD_FAILURE() << unit_name(unit) << " block " << b << " lane " << i << ": value 0x" << std::hex << values[k]
                      << " (scale " << std::dec << want.scales[b] << ") code 0x" << std::hex << codes[k] << ", core 0x"
                      << want.codes[k];
    }
  }
  return errors;
}

class BlockRtl : public ::testing::TestWithParam<int> {};

TEST_P(BlockRtl, DecodeEveryScaleAndCodeMatchesCore) {
  const int unit = GetParam();
  const core::FpFormat element = BlockModel::units()[unit].format.element;
  const uint32_t codes_per_scale = element.code_mask() + 1;
  // Every pair, 32 codes a block: scale s, codes c .. c+31.
  std::vector<uint32_t> codes, scales;
  for (uint32_t s = 0; s < 256; ++s)
    for (uint32_t c = 0; c < codes_per_scale; c += kB) {
      scales.push_back(s);
      for (int i = 0; i < kB; ++i) codes.push_back((c + i) % codes_per_scale);
    }
  BlockModel model;
  model.reset();
  std::vector<uint32_t> values(codes.size());
  model.dequantize(unit, codes.data(), scales.data(), scales.size(), values.data());
  size_t errors = 0, subnormal_products = 0;
  for (size_t k = 0; k < codes.size(); ++k) {
    const uint32_t want = core::mx_decode_element(codes[k], scales[k / kB], element);
    subnormal_products += (want & 0x7F800000u) == 0 && (want & 0x7FFFFFu) != 0;
    if (values[k] != want && ++errors <= 5)
      ADD_FAILURE() << "scale " << scales[k / kB] << " code 0x" << std::hex << codes[k] << ": 0x" << values[k]
                    << ", core 0x" << want;
  }
  EXPECT_EQ(errors, 0u);
  EXPECT_GT(subnormal_products, 0u);                // the scales below 2^-126 shift into FP32's subnormals
  EXPECT_GE(codes.size(), 256u * codes_per_scale);  // FP4: each code twice per block
}

// The values under test at scale code `scale` (blocks of 31 plus the anchor in a rotating
// lane); see the file comment.
std::vector<uint32_t> fixed_scale_blocks(const core::FpFormat& element, uint32_t scale) {
  const int emax = core::largest_normal_exponent(element);
  const uint32_t anchor_field = scale == 0 ? static_cast<uint32_t>(emax) : scale + static_cast<uint32_t>(emax);
  const uint32_t anchor = (anchor_field << 23) | 0x7FFFFFu;
  std::vector<uint32_t> tests;
  auto add = [&](uint32_t magnitude, bool negative) {
    if (magnitude <= anchor) tests.push_back(magnitude | (negative ? 0x80000000u : 0u));
  };
  // Grid points and midpoints (exact in FP32 for these scales), +-2 ulps.
  const double x = std::ldexp(1.0, static_cast<int>(scale) - 127);
  const uint32_t max_mag = element.max_finite_magnitude();
  for (uint32_t k = 0; k <= max_mag; ++k) {
    const double g = core::decode(k, element);
    const double next =
        k < max_mag ? core::decode(k + 1, element) : std::ldexp(1.0, emax + 1);  // where saturation starts
    for (const double p : {g * x, 0.5 * (g + next) * x}) {
      const float f = static_cast<float>(p);
      if (static_cast<double>(f) != p) continue;
      const uint32_t b = bits_of(f);
      for (int d = -2; d <= 2; ++d)
        if (static_cast<int64_t>(b) + d >= 0) add(static_cast<uint32_t>(static_cast<int64_t>(b) + d), (k + d) & 1);
    }
  }
  // Strided sweep of [0, anchor] in bit space; the odd stride varies the low bits.
  constexpr uint32_t kSweep = 1u << 16;
  const uint32_t stride = (anchor / kSweep) | 1u;
  for (uint32_t t = 0; t < kSweep; ++t) add(anchor - t * stride, (t * 2654435761u) >> 31);

  std::vector<uint32_t> values;
  size_t next = 0;
  for (size_t block = 0; next < tests.size(); ++block) {
    const int anchor_lane = static_cast<int>(block % kB);
    for (int i = 0; i < kB; ++i) {
      if (i == anchor_lane)
        values.push_back(anchor | ((block & 2) ? 0x80000000u : 0u));
      else
        values.push_back(next < tests.size() ? tests[next++] : 0u);
    }
  }
  return values;
}

TEST_P(BlockRtl, EncodeAtFixedScalesMatchesCore) {
  const int unit = GetParam();
  const core::FpFormat element = BlockModel::units()[unit].format.element;
  const uint32_t top_scale = 254u - static_cast<uint32_t>(core::largest_normal_exponent(element));
  BlockModel model;
  model.reset();
  size_t total = 0, lifted_subnormals = 0;
  for (const uint32_t scale : {0u, 1u, 2u, 50u, 100u, 127u, 200u, top_scale}) {
    const std::vector<uint32_t> values = fixed_scale_blocks(element, scale);
    const Expected want = core_encode(element, values);
    for (const uint32_t s : want.scales) ASSERT_EQ(s, scale) << "the anchor must pin the scale";
    EXPECT_EQ(check_encode(model, unit, values), 0u) << "scale " << scale;
    total += values.size();
    for (size_t k = 0; k < values.size(); ++k)
      lifted_subnormals += (values[k] & 0x7F800000u) == 0 && (want.codes[k] & element.magnitude_mask()) != 0;
  }
  EXPECT_GT(total, 8u * (1u << 16));
  // FP32 subnormals that the scale lifts to a non-zero element (the RTL normalises them).
  EXPECT_GT(lifted_subnormals, 1000u);
}

// Below scale code 1 - emin_elem an FP32 subnormal can become a normal element (the RTL's
// normalisation path); check every scale code up to two past that, on FP32 subnormals only.
// The exhaustive command's engine (vapr rtl-verify-blocks) on a prefix of the magnitudes: every
// value counted once, both signs, no mismatch, and its anchor the scale's largest magnitude.
TEST_P(BlockRtl, ExhaustiveEncodeEngineChecksEveryValueUpToTheLimit) {
  const int unit = GetParam();
  const core::FpFormat element = BlockModel::units()[unit].format.element;
  const uint32_t emax = static_cast<uint32_t>(core::largest_normal_exponent(element));
  EXPECT_EQ(block_anchor(unit, 127), ((127u + emax) << 23) | 0x7FFFFFu);
  EXPECT_EQ(block_anchor(unit, 0), (emax << 23) | 0x7FFFFFu);
  EXPECT_THROW(block_anchor(unit, 255 - emax), ConfigError);
  const BlockEncodeCheck r = check_block_encode_exhaustive(unit, 127, 2, {}, 0x1FFFFu);
  EXPECT_EQ(r.values, 2u * 0x20000u);
  EXPECT_EQ(r.mismatches, 0u);
  EXPECT_TRUE(r.first_mismatches.empty());
  // The smallest scale code, where FP32 subnormals are lifted into the element's range.
  const BlockEncodeCheck top = check_block_encode_exhaustive(unit, 0, 1, {}, 0x1000u);
  EXPECT_EQ(top.mismatches, 0u);
}

TEST_P(BlockRtl, LiftedSubnormalsAtEverySmallScaleMatchCore) {
  const int unit = GetParam();
  const core::FpFormat element = BlockModel::units()[unit].format.element;
  const int emax = core::largest_normal_exponent(element);
  const int last = 3 - element.min_normal_exponent();
  BlockModel model;
  model.reset();
  size_t normal_results = 0;
  int lowest_nonzero_lead = 23;
  for (int scale = 0; scale <= last; ++scale) {
    const uint32_t anchor_field = static_cast<uint32_t>(scale == 0 ? emax : scale + emax);
    std::vector<uint32_t> values;
    constexpr uint32_t kCount = 31 * 128;
    for (uint32_t t = 0, n = 0; n < kCount; ++t) {
      if (t % kB == 0) {
        values.push_back(anchor_field << 23);  // pins the scale (mantissa 0: the binade's least)
        continue;
      }
      // Every leading-one position, below it a tie, a tie +- 1, all ones or pseudo-random bits.
      const uint32_t lead = n % 23, below = (1u << lead) - 1u, pattern = (n / 23) % 5;
      const uint32_t half = lead > 0 ? 1u << (lead - 1) : 0u;
      const uint32_t low = pattern == 0   ? half
                           : pattern == 1 ? (half + 1) & below
                           : pattern == 2 ? (half - 1) & below
                           : pattern == 3 ? below
                                          : (n * 2654435761u) & below;
      values.push_back((1u << lead) | low | ((n & 1) ? 0x80000000u : 0u));
      ++n;
    }
    while (values.size() % kB) values.push_back(0);
    const Expected want = core_encode(element, values);
    for (const uint32_t s : want.scales) ASSERT_EQ(s, static_cast<uint32_t>(scale));
    EXPECT_EQ(check_encode(model, unit, values), 0u) << "scale " << scale;
    for (size_t k = 0; k < values.size(); ++k) {
      if ((values[k] & 0x7F800000u) != 0 || (values[k] & 0x7FFFFFu) == 0) continue;
      const uint32_t magnitude = want.codes[k] & element.magnitude_mask();
      normal_results += (magnitude >> element.man_bits) != 0;
      if (magnitude != 0)
        lowest_nonzero_lead =
            std::min(lowest_nonzero_lead, static_cast<int>(std::bit_width(values[k] & 0x7FFFFFu)) - 1);
    }
  }
  EXPECT_GT(normal_results, 100u);  // subnormal inputs that became normal elements
  // The lowest leading-one position that can give a non-zero element (the quotient reaches
  // half the smallest subnormal only from there; vapr_block_quant searches no lower), reached.
  EXPECT_EQ(lowest_nonzero_lead, std::max(0, 22 - element.bias() - element.man_bits));
}

// Random blocks: a random top binade per block, elements spread up to 40 binades below it,
// some zeros and FP32 subnormals, mixed signs.
std::vector<uint32_t> random_blocks(size_t blocks, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint32_t> values;
  for (size_t b = 0; b < blocks; ++b) {
    const uint32_t top = 1 + rng() % 254;
    for (int i = 0; i < kB; ++i) {
      const uint32_t r = rng();
      uint32_t mag;
      if (r % 16 == 0)
        mag = 0;
      else if (r % 64 == 1)
        mag = rng() & 0x7FFFFFu;
      else {
        const uint32_t drop = rng() % 41;
        mag = ((top > drop ? top - drop : 0u) << 23) | (rng() & 0x7FFFFFu);
      }
      values.push_back(mag | (rng() & 0x80000000u));
    }
  }
  return values;
}

TEST_P(BlockRtl, RandomBlocksMatchCorePackedAndDecoded) {
  const int unit = GetParam();
  const core::BlockFormat format = BlockModel::units()[unit].format;
  const std::vector<uint32_t> values = random_blocks(4096, 21u + static_cast<uint32_t>(unit));
  BlockModel model;
  model.reset();
  EXPECT_EQ(check_encode(model, unit, values), 0u);

  // Packed layout: codes_o's bytes are core's element stream, block by block.
  std::vector<float> floats(values.size());
  for (size_t k = 0; k < values.size(); ++k) floats[k] = float_of(values[k]);
  const size_t blocks = values.size() / kB;
  std::vector<uint8_t> elements(format.element_bytes(values.size())), scales(blocks);
  core::encode_blocks(floats.data(), floats.size(), format, 1.0f, elements.data(), scales.data());
  const size_t block_bytes = format.element_bytes(kB);
  size_t packed_errors = 0;
  BlockModel::QuantInputs in;
  in.in_valid = true;
  in.out_ready = true;
  const int regs = BlockModel::units()[unit].quant_regs;
  for (size_t b = 0; b < 64; ++b) {  // cycle-level, so the port's bytes can be read
    std::memcpy(in.values.data(), &values[kB * b], sizeof(in.values));
    model.set_quant_inputs(unit, in);
    for (int c = 0; c < regs; ++c) model.tick();  // every register now holds block b
    const BlockModel::QuantOutputs out = model.quant_outputs(unit);
    ASSERT_TRUE(out.out_valid);
    if (std::memcmp(out.packed.data(), &elements[block_bytes * b], block_bytes) != 0 || out.scale != scales[b])
      ++packed_errors;
  }
  in.in_valid = false;
  model.set_quant_inputs(unit, in);
  for (int c = 0; c < regs; ++c) model.tick();
  EXPECT_EQ(packed_errors, 0u);

  // The dequantiser decodes the quantiser's output exactly as core does.
  std::vector<uint32_t> codes(values.size()), block_scales(blocks), decoded(values.size());
  model.quantize(unit, values.data(), blocks, codes.data(), block_scales.data());
  model.dequantize(unit, codes.data(), block_scales.data(), blocks, decoded.data());
  std::vector<float> want(values.size());
  core::decode_blocks(elements.data(), scales.data(), values.size(), format, 1.0f, want.data());
  size_t errors = 0;
  for (size_t k = 0; k < values.size(); ++k)
    if (decoded[k] != bits_of(want[k]) && ++errors <= 5)
      ADD_FAILURE() << "value " << k << ": 0x" << std::hex << decoded[k] << ", core 0x" << bits_of(want[k]);
  EXPECT_EQ(errors, 0u);
}

struct EdgeCase {
  std::string name;
  BlockModel::Block values;
  uint32_t want_scale;                                    // from the specification
  std::vector<std::pair<int, uint32_t>> want_codes = {};  // (lane, code), from the specification
};

TEST_P(BlockRtl, ScaleEdgeCasesMatchCoreAndTheSpecification) {
  const int unit = GetParam();
  const core::FpFormat element = BlockModel::units()[unit].format.element;
  const int emax = core::largest_normal_exponent(element);
  const uint32_t max_code = element.max_finite_magnitude();
  auto filled = [](uint32_t v) {
    BlockModel::Block b;
    b.fill(v);
    return b;
  };
  std::vector<EdgeCase> cases;
  {
    BlockModel::Block b = filled(0);
    for (int i = 1; i < kB; i += 2) b[i] = 0x80000000u;
    EdgeCase c{"all zeros, both signs", b, 0};
    for (int i = 0; i < kB; ++i) c.want_codes.push_back({i, i % 2 ? element.sign_mask() : 0u});
    cases.push_back(c);
  }
  {
    BlockModel::Block b = filled(0x3F800000u);
    b[7] = 0x7FC00001u;
    cases.push_back({"one NaN", b, 0xFF});
    b[7] = 0xFF800001u;  // negative signalling NaN
    cases.push_back({"one negative NaN", b, 0xFF});
  }
  {
    BlockModel::Block b = filled(0x40000000u);
    b[0] = 0x7F800000u;
    cases.push_back({"+Inf", b, 0xFF});
    b[0] = 0x3F800000u;
    b[31] = 0xFF800000u;
    cases.push_back({"-Inf", b, 0xFF});
  }
  {
    BlockModel::Block b;
    for (int i = 0; i < kB; ++i) b[i] = (0x7FFFFFu >> i) | (i % 3 == 0 ? 0x80000000u : 0u);
    cases.push_back({"FP32 subnormals only", b, 0});  // amax < 2^-126: clamps to 2^-127
  }
  {
    // amax = (2 - 2^-23) * 2^emax: floor(log2) = emax, X = 1, and the element saturates.
    BlockModel::Block b = filled(0x3F800000u);
    b[3] = (static_cast<uint32_t>(127 + emax) << 23) | 0x7FFFFFu;
    cases.push_back({"amax mantissa above the element's largest", b, 127, {{3, max_code}}});
  }
  {
    BlockModel::Block b = filled(0x00000001u);
    b[12] = 0x7F7FFFFFu;  // FLT_MAX
    b[13] = 0xFF7FFFFFu;
    cases.push_back(
        {"FLT_MAX amax", b, static_cast<uint32_t>(254 - emax), {{12, max_code}, {13, element.sign_mask() | max_code}}});
  }
  {
    BlockModel::Block b;
    for (int i = 0; i < kB; ++i)
      b[i] = ((0x3F000000u + 0x00123457u * static_cast<uint32_t>(i)) & 0x3FFFFFFFu) | (i % 2 ? 0x80000000u : 0u);
    b[20] = 0xC2C80000u;  // -100: the largest magnitude is negative
    cases.push_back({"mixed signs, negative amax", b, static_cast<uint32_t>(127 + 6 - emax)});
  }
  {
    // amax exactly 2^emax: X = 1 and amax is the element's largest power of two.
    BlockModel::Block b = filled(0xBF400000u);
    b[31] = static_cast<uint32_t>(127 + emax) << 23;
    cases.push_back({"amax = 2^emax", b, 127});
  }
  {
    // The smallest amax whose scale does not clamp: 2^(emax - 126), scale code 1.
    BlockModel::Block b = filled(0x00000003u);
    b[0] = static_cast<uint32_t>(1 + emax) << 23;
    cases.push_back({"first unclamped scale", b, 1});
    b[0] = (static_cast<uint32_t>(emax) << 23) | 0x7FFFFFu;  // just below: clamps
    cases.push_back({"last clamped scale", b, 0});
  }

  for (EdgeCase& c : cases)
    if (c.want_scale == 0xFF)
      for (int i = 0; i < kB; ++i) c.want_codes.push_back({i, 0u});  // a NaN block's codes are 0

  BlockModel model;
  model.reset();
  for (const EdgeCase& c : cases) {
    SCOPED_TRACE(c.name);
    uint32_t codes[kB], scale = 0;
    model.quantize(unit, c.values.data(), 1, codes, &scale);
    float block[kB];
    uint32_t want_codes[kB];
    for (int i = 0; i < kB; ++i) block[i] = float_of(c.values[i]);
    const uint32_t want_scale = core::mx_encode_block(block, kB, element, want_codes);
    EXPECT_EQ(scale, want_scale);
    EXPECT_EQ(want_scale, c.want_scale) << "core vs the specification";
    for (int i = 0; i < kB; ++i) EXPECT_EQ(codes[i], want_codes[i]) << "lane " << i;
    for (const auto& [lane, code] : c.want_codes) {
      EXPECT_EQ(codes[lane], code) << "lane " << lane << " vs the specification";
    }
  }
}

// core encodes a tensor's last, partial block over its n values; the RTL always takes 32, and
// zeros in the unused lanes leave the scale and the other codes as core's partial block has them.
TEST_P(BlockRtl, ZeroPaddedPartialBlockIsCoresPartialBlock) {
  const int unit = GetParam();
  const core::FpFormat element = BlockModel::units()[unit].format.element;
  BlockModel model;
  model.reset();
  const std::vector<uint32_t> random = random_blocks(64, 77);
  for (int b = 0; b < 64; ++b) {
    const int n = 1 + b % (kB - 1);
    BlockModel::Block values{};
    float block[kB];
    for (int i = 0; i < n; ++i) {
      values[i] = random[kB * b + i];
      block[i] = float_of(values[i]);
    }
    uint32_t codes[kB], scale = 0, want[kB];
    model.quantize(unit, values.data(), 1, codes, &scale);
    EXPECT_EQ(scale, core::mx_encode_block(block, n, element, want)) << "n " << n;
    for (int i = 0; i < n; ++i) EXPECT_EQ(codes[i], want[i]) << "n " << n << " lane " << i;
  }
}

INSTANTIATE_TEST_SUITE_P(Formats, BlockRtl, ::testing::Range(0, BlockModel::kUnits),
                         [](const ::testing::TestParamInfo<int>& p) { return unit_name(p.param); });

// ---------------------------------------------------------------- handshakes

struct RunStats {
  uint64_t accepted = 0;
  uint64_t delivered = 0;
  uint64_t errors = 0;
  uint64_t min_latency = ~uint64_t{0};
  uint64_t max_latency = 0;
  uint64_t first_delivery_cycle = 0;
};

// Drives unit `unit`'s quantiser (or dequantiser) for `cycles` cycles with random blocks;
// p_valid / p_ready: probability that the source offers a block / the sink takes one.
RunStats drive(BlockModel& model, int unit, bool dequant, uint64_t cycles, double p_valid, double p_ready,
               uint32_t seed) {
  const core::FpFormat element = BlockModel::units()[unit].format.element;
  std::mt19937 rng(seed);
  std::bernoulli_distribution valid_dist(p_valid), ready_dist(p_ready);
  struct Issued {
    BlockModel::Block in;
    uint32_t scale;
    uint64_t cycle;
  };
  std::deque<Issued> in_flight;
  RunStats st;
  BlockModel::Block pending{};
  uint32_t pending_scale = 0;
  bool have_pending = false;
  auto check = [&](const Issued& op, const BlockModel::Block& result, uint32_t result_scale) {
    if (dequant) {
      for (int i = 0; i < kB; ++i)
        if (result[i] != core::mx_decode_element(op.in[i], op.scale, element)) return false;
      return true;
    }
    float block[kB];
    uint32_t want[kB];
    for (int i = 0; i < kB; ++i) block[i] = float_of(op.in[i]);
    if (core::mx_encode_block(block, kB, element, want) != result_scale) return false;
    for (int i = 0; i < kB; ++i)
      if (want[i] != result[i]) return false;
    return true;
  };
  auto deliver = [&](uint64_t cycle, const BlockModel::Block& result, uint32_t scale) {
    if (in_flight.empty()) {
      ++st.errors;  // a block nobody put in
      return;
    }
    const Issued op = in_flight.front();
    in_flight.pop_front();
    const uint64_t latency = cycle - op.cycle;
    st.min_latency = std::min(st.min_latency, latency);
    st.max_latency = std::max(st.max_latency, latency);
    if (!check(op, result, scale)) ++st.errors;
    if (st.delivered++ == 0) st.first_delivery_cycle = cycle;
  };
  for (uint64_t cycle = 0;; ++cycle) {
    const bool driving = cycle < cycles;
    if (!driving && in_flight.empty()) break;
    if (cycle > cycles + 16) {
      ++st.errors;  // a block never left
      break;
    }
    if (driving && !have_pending) {  // the source holds its block until it is accepted
      const std::vector<uint32_t> v = random_blocks(1, rng());
      std::copy(v.begin(), v.end(), pending.begin());
      if (dequant)
        for (uint32_t& c : pending) c &= element.code_mask();
      pending_scale = rng() & 0xFFu;
      have_pending = true;
    }
    const bool in_valid = driving && valid_dist(rng);
    const bool out_ready = !driving || ready_dist(rng);  // drain once the source stops
    bool in_ready, out_valid;
    BlockModel::Block result;
    uint32_t result_scale = 0;
    if (dequant) {
      model.set_dequant_inputs(unit, {pending, pending_scale, in_valid, out_ready});
      const BlockModel::DequantOutputs out = model.dequant_outputs(unit);
      in_ready = out.in_ready;
      out_valid = out.out_valid;
      result = out.values;
    } else {
      model.set_quant_inputs(unit, {pending, in_valid, out_ready});
      const BlockModel::QuantOutputs out = model.quant_outputs(unit);
      in_ready = out.in_ready;
      out_valid = out.out_valid;
      result = out.codes;
      result_scale = out.scale;
    }
    if (in_valid && in_ready) {
      in_flight.push_back({pending, pending_scale, cycle});
      ++st.accepted;
      have_pending = false;
    }
    if (out_valid && out_ready) deliver(cycle, result, result_scale);
    model.tick();
  }
  const bool busy = dequant ? model.dequant_outputs(unit).busy : model.quant_outputs(unit).busy;
  if (busy) ++st.errors;  // nothing may remain
  return st;
}

struct HandshakeCase {
  int unit;
  bool dequant;
};

class BlockRtlHandshake : public ::testing::TestWithParam<HandshakeCase> {};

int regs_of(const HandshakeCase& c) {
  const BlockModel::UnitConfig& u = BlockModel::units()[c.unit];
  return c.dequant ? u.dequant_regs : u.quant_regs;
}

TEST_P(BlockRtlHandshake, NeverStalledIsOneBlockPerCycleAtTheDocumentedLatency) {
  const HandshakeCase c = GetParam();
  BlockModel model;
  model.reset();
  constexpr uint64_t kCycles = 500;
  const RunStats st = drive(model, c.unit, c.dequant, kCycles, 1.0, 1.0, 7);
  EXPECT_EQ(st.errors, 0u);
  EXPECT_EQ(st.accepted, kCycles);
  EXPECT_EQ(st.delivered, kCycles);
  EXPECT_EQ(st.min_latency, static_cast<uint64_t>(regs_of(c)));
  EXPECT_EQ(st.max_latency, static_cast<uint64_t>(regs_of(c)));
  EXPECT_EQ(st.first_delivery_cycle, static_cast<uint64_t>(regs_of(c)));
}

TEST_P(BlockRtlHandshake, RandomStallsLoseNothingAndKeepOrder) {
  const HandshakeCase c = GetParam();
  BlockModel model;
  model.reset();
  const double patterns[][2] = {{0.5, 0.5}, {0.9, 0.3}, {0.3, 0.9}, {1.0, 0.6}};
  uint32_t seed = 300;
  for (const auto& p : patterns) {
    const RunStats st = drive(model, c.unit, c.dequant, 1000, p[0], p[1], seed++);
    EXPECT_EQ(st.errors, 0u) << "p_valid " << p[0] << " p_ready " << p[1];
    EXPECT_EQ(st.delivered, st.accepted);
    EXPECT_GT(st.accepted, 200u);
    EXPECT_GE(st.min_latency, static_cast<uint64_t>(regs_of(c)));
  }
}

TEST_P(BlockRtlHandshake, FlushEmptiesTheUnit) {
  const HandshakeCase c = GetParam();
  const int regs = regs_of(c);
  BlockModel model;
  model.reset();
  BlockModel::Block ones;
  ones.fill(0x3F800000u);
  auto set = [&](bool valid) {
    if (c.dequant)
      model.set_dequant_inputs(c.unit, {ones, 127, valid, false});
    else
      model.set_quant_inputs(c.unit, {ones, valid, false});
  };
  auto busy = [&] { return c.dequant ? model.dequant_outputs(c.unit).busy : model.quant_outputs(c.unit).busy; };
  auto out_valid = [&] {
    return c.dequant ? model.dequant_outputs(c.unit).out_valid : model.quant_outputs(c.unit).out_valid;
  };
  set(true);  // the sink is not ready: the registers fill
  for (int i = 0; i < regs + 2; ++i) model.tick();
  EXPECT_EQ(busy(), regs > 0);
  set(false);
  model.set_flush(true);
  model.tick();
  model.set_flush(false);
  EXPECT_FALSE(busy());
  EXPECT_FALSE(out_valid());
}

std::vector<HandshakeCase> handshake_cases() {
  std::vector<HandshakeCase> cases;
  for (int u = 0; u < BlockModel::kUnits; ++u) {
    cases.push_back({u, false});
    cases.push_back({u, true});
  }
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Units, BlockRtlHandshake, ::testing::ValuesIn(handshake_cases()),
                         [](const ::testing::TestParamInfo<HandshakeCase>& p) {
                           return unit_name(p.param.unit) + (p.param.dequant ? "_dequant" : "_quant");
                         });

}  // namespace
}  // namespace vapr::rtl
