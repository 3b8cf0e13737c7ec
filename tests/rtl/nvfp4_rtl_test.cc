// vapr_nvfp4_quant / vapr_nvfp4_dequant and the FP32 divider and multiplier they are built
// from (vapr_verif_nvfp4_top) against vapr::core (block_convert.h) and the host's IEEE floats:
// * vapr_fp32_div / vapr_fp32_mul: every pair of a set of edge operands (zeros, subnormals,
//   the smallest normal, one, the largest finite, Inf, NaN) with all four sign pairs, then
//   random operands over the whole range and at nearby exponents, where results go
//   subnormal, round up into the normal range, or overflow;
// * the quantiser on 160 K random blocks in the five families of rtl/harness's nvfp4_check.h
//   (tensor scales near, far from and unrelated to the block's, specials, E2M1's ties); a
//   single-rounding reference (the quotient in double precision) must disagree with core on
//   some tie elements, so these inputs do tell the recipe's double rounding apart;
// * the dequantiser: every (E4M3 scale code, E2M1 code) pair under several tensor scales
//   (NaN results compared as NaN: the RTL writes 0x7FC00000, the host's payload may differ);
// * the handshake: random stalls lose nothing and keep order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <random>
#include <sstream>
#include <vector>

#include "vapr/core/block_convert.h"
#include "vapr/core/convert.h"
#include "tests/support/fp32_bits.h"
#include "vapr/rtl/models.h"
#include "vapr/rtl/nvfp4_check.h"

namespace vapr::rtl {
namespace {

constexpr int kB = Nvfp4Model::kBlockSize;

using test::bits_of;
using test::float_of;
// Bit-exact, except that any NaN equals any NaN (IEEE leaves payloads open).
bool same_value(uint32_t rtl, float expected) {
  return std::isnan(expected) ? std::isnan(float_of(rtl)) : rtl == bits_of(expected);
}

TEST(Nvfp4Rtl, Fp32DivideAndMultiplyMatchTheHostOnEdgeAndRandomOperands) {
  Nvfp4Model model;
  const uint32_t edges[] = {0,          1,          2,          3,          0x007FFFFF, 0x00400000, 0x00800000,
                            0x00800001, 0x33FFFFFF, 0x34000000, 0x3F7FFFFF, 0x3F800000, 0x3F800001, 0x40C00000,
                            0x7F7FFFFF, 0x7F000000, 0x7F800000, 0x7FC00000, 0x7F800001, 0x0FF00000};
  size_t checked = 0, bad_div = 0, bad_mul = 0;
  auto check = [&](uint32_t a, uint32_t b) {
    ++checked;
    if (!same_value(model.divide(a, b), float_of(a) / float_of(b)) && ++bad_div <= 5)
      ADD_FAILURE() << std::hex << a << " / " << b << ": rtl " << model.divide(a, b) << ", host "
                    << bits_of(float_of(a) / float_of(b));
    if (!same_value(model.multiply(a, b), float_of(a) * float_of(b)) && ++bad_mul <= 5)
      ADD_FAILURE() << std::hex << a << " * " << b << ": rtl " << model.multiply(a, b) << ", host "
                    << bits_of(float_of(a) * float_of(b));
  };
  for (uint32_t a : edges)
    for (uint32_t b : edges)
      for (uint32_t signs = 0; signs < 4; ++signs) check(a ^ ((signs & 1u) << 31), b ^ ((signs & 2u) << 30));
  std::mt19937_64 rng(0xD1F1DE);
  for (int i = 0; i < 400000; ++i) {
    uint32_t a = static_cast<uint32_t>(rng()), b = static_cast<uint32_t>(rng());
    switch (i % 4) {
      case 1: {  // nearby exponents: quotients near one, products near the edges of the range
        const uint32_t e = ((a >> 23) & 0xFFu) + static_cast<uint32_t>(rng() % 61) - 30;
        b = (b & 0x807FFFFFu) | ((e & 0xFFu) << 23);
        break;
      }
      case 2: a &= 0x80FFFFFFu; break;  // small dividends / factors: subnormal results
      case 3: b &= 0x80FFFFFFu; break;  // small divisors: overflow
      default: break;
    }
    check(a, b);
  }
  EXPECT_EQ(bad_div, 0u);
  EXPECT_EQ(bad_mul, 0u);
  EXPECT_GT(checked, 400000u);
}

TEST(Nvfp4Rtl, QuantiserMatchesCoreOnRandomBlocksTiesAndSpecials) {
  // 32,000 batches of 8 blocks, the five families of nvfp4_check.h in turn, on two models.
  const Nvfp4RandomCheck r = check_nvfp4_random(160000, 2, 0x4F4E56);
  EXPECT_EQ(r.mismatches, 0u) << "of " << r.blocks
                              << " blocks; first: " << (r.first_mismatches.empty() ? "" : r.first_mismatches[0]);
  EXPECT_EQ(r.blocks, 160000u);
  for (size_t f = 0; f < kNvfp4Families.size(); ++f) EXPECT_EQ(r.family_blocks[f], 32000u) << kNvfp4Families[f];
  // The tie family reaches the cases where rounding twice differs from rounding once.
  EXPECT_GT(r.single_rounding_differs, r.tie_elements / 100) << "of " << r.tie_elements << " tie elements";
  RecordProperty("tie_elements", static_cast<int>(r.tie_elements));
  RecordProperty("single_rounding_differs", static_cast<int>(r.single_rounding_differs));
}

TEST(Nvfp4Rtl, TheSameSeedGivesTheSameBlocksWhateverTheThreads) {
  const Nvfp4RandomCheck one = check_nvfp4_random(4000, 1, 7), two = check_nvfp4_random(4000, 2, 7);
  EXPECT_EQ(one.tie_elements, two.tie_elements);
  EXPECT_EQ(one.single_rounding_differs, two.single_rounding_differs);
  EXPECT_NE(one.single_rounding_differs, check_nvfp4_random(4000, 1, 8).single_rounding_differs);
}

TEST(Nvfp4Rtl, DequantiserMatchesCoreOnEveryScaleAndCode) {
  Nvfp4Model model;
  model.reset();
  // 256 scale codes x 16 element codes, one block per scale code holding every element code.
  std::vector<uint32_t> codes(256 * kB), scales(256), values(256 * kB);
  for (uint32_t s = 0; s < 256; ++s) {
    scales[s] = s;
    for (int i = 0; i < kB; ++i) codes[kB * s + i] = static_cast<uint32_t>(i);
  }
  for (uint32_t tensor_scale : {0x3F800000u, 0x3A1C0000u, 0x00800000u, 0x00000003u, 0x7F7FFFFFu, 0x5F000000u,
                                0x80000000u, 0x00000000u, 0x7F800000u, 0xFFC00000u, 0xBE99999Au}) {
    model.set_tensor_scale(tensor_scale);
    model.dequantize(codes.data(), scales.data(), 256, values.data());
    size_t bad = 0;
    for (uint32_t s = 0; s < 256; ++s) {
      float expected[kB];
      core::nvfp4_decode_block(s, codes.data() + kB * s, kB, float_of(tensor_scale), expected);
      for (int i = 0; i < kB; ++i)
        if (!same_value(values[kB * s + i], expected[i]) && ++bad <= 5)
          ADD_FAILURE() << std::hex << "tensor scale " << tensor_scale << " scale " << s << " code " << i << ": rtl "
                        << values[kB * s + i] << " core " << bits_of(expected[i]);
    }
    EXPECT_EQ(bad, 0u) << std::hex << "tensor scale " << tensor_scale;
  }
}

TEST(Nvfp4Rtl, RandomStallsLoseNothingAndKeepOrder) {
  Nvfp4Model model;
  model.reset();
  std::mt19937_64 rng(0x57A11);
  std::vector<Nvfp4TestBlock> sent_blocks;
  for (int i = 0; i < 300; ++i)
    sent_blocks.push_back(nvfp4_test_block(rng, 0, i == 0 ? 0.0f : sent_blocks[0].tensor_scale));
  const float tensor_scale = sent_blocks[0].tensor_scale;
  model.set_tensor_scale(bits_of(tensor_scale));
  std::deque<size_t> expected_order;
  size_t sent = 0, received = 0;
  Nvfp4Model::QuantInputs in;
  for (int cycle = 0; received < sent_blocks.size(); ++cycle) {
    ASSERT_LT(cycle, 5000) << "the quantiser stopped delivering";
    in.in_valid = sent < sent_blocks.size() && rng() % 3 != 0;
    in.out_ready = rng() % 2 == 0;
    if (in.in_valid) std::copy(sent_blocks[sent].values.begin(), sent_blocks[sent].values.end(), in.values.begin());
    model.set_quant_inputs(in);
    const Nvfp4Model::QuantOutputs out = model.quant_outputs();
    if (out.out_valid && in.out_ready) {
      ASSERT_FALSE(expected_order.empty()) << "a block came out that was never sent";
      const size_t b = expected_order.front();
      expected_order.pop_front();
      std::vector<float> v(kB);
      std::memcpy(v.data(), sent_blocks[b].values.data(), kB * 4);
      uint32_t expected[kB];
      EXPECT_EQ(out.scale, core::nvfp4_encode_block(v.data(), kB, tensor_scale, expected)) << "block " << b;
      for (int i = 0; i < kB; ++i) EXPECT_EQ(out.codes[i], expected[i]) << "block " << b << " element " << i;
      ++received;
    }
    if (in.in_valid && out.in_ready) expected_order.push_back(sent++);
    model.tick();
  }
  EXPECT_EQ(received, sent_blocks.size());
}

}  // namespace
}  // namespace vapr::rtl
