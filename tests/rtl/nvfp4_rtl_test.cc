// vapr_nvfp4_quant / vapr_nvfp4_dequant and the FP32 divider and multiplier they are built
// from (vapr_verif_nvfp4_top) against vapr::core (block_convert.h) and the host's IEEE floats:
// * vapr_fp32_div / vapr_fp32_mul: every pair of a set of edge operands (zeros, subnormals,
//   the smallest normal, one, the largest finite, Inf, NaN) with all four sign pairs, then
//   random operands over the whole range and at nearby exponents, where results go
//   subnormal, round up into the normal range, or overflow;
// * the quantiser on random blocks (fixed seed) in four families: values around one binade
//   with the tensor scale core derives; the same with tensor scales far from it, which push
//   the block scale to E4M3's saturation, subnormals or zero; arbitrary tensor scales
//   (subnormal, huge, negative, zero, Inf, NaN); FP32 subnormals, NaN and Inf in blocks;
// * E2M1's ties: elements at (and one FP32 ulp beside) D times every E2M1 value and decision
//   point, where FP32 rounds the quotient onto the point and E2M1's own tie rule decides. A
//   single-rounding reference (the quotient in double precision) disagrees with core on
//   some of them, so these inputs do tell the recipe's double rounding apart;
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
#include "vapr/rtl/models.h"

namespace vapr::rtl {
namespace {

constexpr int kB = Nvfp4Model::kBlockSize;

uint32_t bits_of(float f) {
  uint32_t b;
  std::memcpy(&b, &f, 4);
  return b;
}
float float_of(uint32_t b) {
  float f;
  std::memcpy(&f, &b, 4);
  return f;
}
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

// One block of the families the file comment lists, and its tensor scale.
struct TestBlock {
  std::vector<uint32_t> values;
  float tensor_scale = 1;
};

TestBlock random_block(std::mt19937_64& rng, int family) {
  TestBlock t;
  t.values.resize(kB);
  const int binade = static_cast<int>(rng() % 254) + 1;
  for (uint32_t& v : t.values) {
    v = static_cast<uint32_t>(rng());
    if (family <= 1) {
      const int e = std::clamp(binade + static_cast<int>(rng() % 13) - 6, 0, 254);
      v = (v & 0x807FFFFFu) | (static_cast<uint32_t>(e) << 23);
    }
    if (family == 3 && rng() % 3 == 0) v &= 0x807FFFFFu;
    if (family == 3 && rng() % 40 == 0) v = (rng() % 2) ? 0x7F800000u : 0xFFC00001u;
  }
  const float derived = core::nvfp4_tensor_scale(reinterpret_cast<const float*>(t.values.data()), kB);
  switch (family) {
    case 1: t.tensor_scale = derived * float_of(static_cast<uint32_t>((rng() % 41) + 107) << 23); break;
    case 2: {
      uint32_t s = static_cast<uint32_t>(rng()) & 0x7FFFFFFFu;
      if (rng() % 6 == 0) s &= 0x007FFFFFu;
      if (rng() % 20 == 0) s = static_cast<uint32_t>(rng());  // negative, Inf, NaN
      if (rng() % 40 == 0) s = 0;
      t.tensor_scale = float_of(s);
      break;
    }
    default: t.tensor_scale = derived; break;
  }
  return t;
}

// Element i > 0 of the block at (or one ulp beside) D times an E2M1 value or decision point,
// D the block's decode scale under `tensor_scale` (0: the one core derives from the block);
// element 0 keeps the block's largest magnitude.
TestBlock tie_block(std::mt19937_64& rng, float tensor_scale) {
  TestBlock t = random_block(rng, 0);
  if (tensor_scale != 0) t.tensor_scale = tensor_scale;
  uint32_t codes[kB];
  std::vector<float> v(kB);
  std::memcpy(v.data(), t.values.data(), kB * 4);
  const uint32_t scale = core::nvfp4_encode_block(v.data(), kB, t.tensor_scale, codes);
  const float d = core::decode(scale, core::kE4M3Fn) * t.tensor_scale;
  static constexpr float kPoints[] = {0.25f, 0.5f, 0.75f, 1.0f, 1.25f, 1.5f, 1.75f,  2.0f,
                                      2.5f,  3.0f, 3.5f,  4.0f, 5.0f,  6.0f, 0.0625f};
  uint32_t largest = 0;
  for (uint32_t x : t.values) largest = std::max(largest, x & 0x7FFFFFFFu);
  for (int i = 0; i < kB; ++i) {
    uint32_t x = bits_of(kPoints[rng() % std::size(kPoints)] * d);
    x = static_cast<uint32_t>(static_cast<int64_t>(x) + static_cast<int64_t>(rng() % 3) - 1);
    if (rng() % 2) x ^= 0x80000000u;
    t.values[i] = std::min(x & 0x7FFFFFFFu, largest) | (x & 0x80000000u);  // keeps the block's scale
  }
  t.values[0] = largest;
  return t;
}

// E2M1 of the exact quotient V / D (one rounding, double precision; D positive and finite),
// the rule the tests must tell apart from core's FP32 quotient then E2M1.
uint32_t single_rounding_code(uint32_t v, float d) {
  const double q = static_cast<double>(float_of(v)) / static_cast<double>(d);
  static constexpr double kValues[] = {0, 0.5, 1, 1.5, 2, 3, 4, 6};
  const double m = std::fabs(q);
  uint32_t best = 0;
  for (uint32_t c = 1; c < 8; ++c) {
    const double here = std::fabs(m - kValues[c]), there = std::fabs(m - kValues[best]);
    if (here < there || (here == there && c % 2 == 0)) best = c;
  }
  return (std::signbit(q) ? 8u : 0u) | best;
}

TEST(Nvfp4Rtl, QuantiserMatchesCoreOnRandomBlocksTiesAndSpecials) {
  Nvfp4Model model;
  model.reset();
  std::mt19937_64 rng(0x4F4E56);
  size_t blocks = 0, bad = 0, tie_elements = 0, single_rounding_differs = 0;
  for (int family = 0; family <= 4; ++family) {
    // One tensor scale per batch: the units take it as a register.
    for (int batch = 0; batch < 4000; ++batch) {
      std::vector<TestBlock> batch_blocks;
      for (int i = 0; i < 8; ++i)
        batch_blocks.push_back(family == 4 ? tie_block(rng, i == 0 ? 0.0f : batch_blocks[0].tensor_scale)
                                           : random_block(rng, family));
      const float tensor_scale = batch_blocks[0].tensor_scale;
      std::vector<uint32_t> values;
      for (const TestBlock& t : batch_blocks) values.insert(values.end(), t.values.begin(), t.values.end());
      std::vector<uint32_t> codes(values.size()), scales(batch_blocks.size());
      model.set_tensor_scale(bits_of(tensor_scale));
      model.quantize(values.data(), batch_blocks.size(), codes.data(), scales.data());
      for (size_t b = 0; b < batch_blocks.size(); ++b, ++blocks) {
        std::vector<float> v(kB);
        std::memcpy(v.data(), values.data() + kB * b, kB * 4);
        uint32_t expected[kB];
        const uint32_t scale = core::nvfp4_encode_block(v.data(), kB, tensor_scale, expected);
        bool same = scales[b] == scale;
        for (int i = 0; i < kB; ++i) same = same && codes[kB * b + i] == expected[i];
        if (!same && ++bad <= 5) {
          std::ostringstream what;
          what << std::hex << "family " << family << " tensor scale " << bits_of(tensor_scale) << ": scale rtl "
               << scales[b] << " core " << scale;
          for (int i = 0; i < kB; ++i)
            what << "\n  " << values[kB * b + i] << " rtl " << codes[kB * b + i] << " core " << expected[i];
          ADD_FAILURE() << what.str();
        }
        if (family == 4) {
          const float d = core::decode(scale, core::kE4M3Fn) * tensor_scale;
          for (int i = 0; i < kB && d > 0 && std::isfinite(d); ++i, ++tie_elements)
            single_rounding_differs += single_rounding_code(values[kB * b + i], d) != expected[i];
        }
      }
    }
  }
  EXPECT_EQ(bad, 0u) << "of " << blocks << " blocks";
  EXPECT_EQ(blocks, 5u * 4000 * 8);
  RecordProperty("tie_elements", static_cast<int>(tie_elements));
  RecordProperty("single_rounding_differs", static_cast<int>(single_rounding_differs));
  // The tie family reaches the cases where rounding twice differs from rounding once.
  EXPECT_GT(single_rounding_differs, 10u) << "of " << tie_elements << " tie elements";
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
  std::vector<TestBlock> sent_blocks;
  for (int i = 0; i < 300; ++i) sent_blocks.push_back(random_block(rng, 0));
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
