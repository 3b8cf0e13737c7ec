// Block encode/decode (block_convert.h) against three things written independently of it:
// - the committed ml_dtypes/numpy vectors (elements under a scale, MX and NVFP4 blocks);
// - an oracle below that works in double arithmetic and picks element codes by searching a
//   table of the format's values (no bit manipulation, no round_raw);
// - edge cases whose answers are worked out by hand from OCP MX v1.0 and block_convert.h.
// The last tests are the mutation check, in the style of tests/verify's TiesAway mutant: the
// same encoder with ties away from zero, or with another scale exponent, must fail them.
#include "vapr/core/block_convert.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "tests/core/block_reference.h"
#include "vapr/core/format_name.h"

namespace vapr::core {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
const float kNaN = std::numeric_limits<float>::quiet_NaN();

float as_float(uint32_t bits) {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}
uint32_t as_bits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

// ---- the oracle -------------------------------------------------------------------------

// The non-negative finite values of an element format with their codes, from the definition
// (OCP MX v1.0 section 5.3 tables): normal (1 + m/2^M) * 2^(e - bias), subnormal
// (m/2^M) * 2^(1 - bias); E4M3's S.1111.111 is NaN, E5M2's top exponent is Inf/NaN.
struct Table {
  std::vector<double> value;
  std::vector<uint32_t> code;
  uint32_t sign_mask = 0;
};

Table table_of(int e_bits, int m_bits, bool e4m3, bool e5m2) {
  Table t;
  const int bias = (1 << (e_bits - 1)) - 1;
  for (uint32_t c = 0; c < (1u << (e_bits + m_bits)); ++c) {
    const int e = static_cast<int>(c >> m_bits);
    const int m = static_cast<int>(c & ((1u << m_bits) - 1));
    if (e4m3 && c == 0x7F) continue;
    if (e5m2 && e == 31) continue;
    const double frac = static_cast<double>(m) / (1 << m_bits);
    t.value.push_back(e == 0 ? std::ldexp(frac, 1 - bias) : std::ldexp(1 + frac, e - bias));
    t.code.push_back(c);
  }
  t.sign_mask = 1u << (e_bits + m_bits);
  return t;
}

const Table& table_for(const std::string& name) {
  static const Table e4m3 = table_of(4, 3, true, false), e5m2 = table_of(5, 2, false, true),
                     e2m3 = table_of(2, 3, false, false), e3m2 = table_of(3, 2, false, false),
                     e2m1 = table_of(2, 1, false, false);
  if (name == "mxfp8e4m3" || name == "e4m3") return e4m3;
  if (name == "mxfp8e5m2") return e5m2;
  if (name == "mxfp6e2m3") return e2m3;
  if (name == "mxfp6e3m2") return e3m2;
  return e2m1;  // mxfp4, nvfp4
}

// Nearest table value, ties to the even code, saturating at the largest value.
uint32_t quantize(double x, const Table& t) {
  const uint32_t sign = std::signbit(x) ? t.sign_mask : 0u;
  const double a = std::fabs(x);
  if (a >= t.value.back()) return sign | t.code.back();
  size_t hi = 0;
  while (t.value[hi] <= a) ++hi;  // t.value[hi - 1] <= a < t.value[hi]
  const double below = a - t.value[hi - 1], above = t.value[hi] - a;
  const uint32_t lo_code = t.code[hi - 1], hi_code = t.code[hi];
  const uint32_t pick = below < above ? lo_code : above < below ? hi_code : ((lo_code & 1u) ? hi_code : lo_code);
  return sign | pick;
}

int emax_of(const Table& t) { return std::ilogb(t.value.back()); }

struct OracleBlock {
  uint32_t scale;
  std::vector<uint32_t> codes;
};

OracleBlock oracle_mx(const std::vector<float>& v, const std::string& name) {
  const Table& t = table_for(name);
  double amax = 0;
  for (float x : v) {
    if (!std::isfinite(x)) return {0xFF, std::vector<uint32_t>(v.size(), 0)};
    amax = std::max(amax, std::fabs(static_cast<double>(x)));
  }
  int s = amax == 0 ? -127 : std::ilogb(amax) - emax_of(t);
  s = std::clamp(s, -127, 127);
  OracleBlock out{static_cast<uint32_t>(s + 127), {}};
  for (float x : v) out.codes.push_back(quantize(std::ldexp(static_cast<double>(x), -s), t));
  return out;
}

// An FP32 operation done in double and rounded once to float: exact for + - * / of floats.
float f32(double x) { return static_cast<float>(x); }

OracleBlock oracle_nvfp4(const std::vector<float>& v, float tensor_scale) {
  const Table& e4m3 = table_for("e4m3");
  const Table& e2m1 = table_for("nvfp4");
  double amax = 0;
  for (float x : v) {
    if (!std::isfinite(x)) return {0x7F, std::vector<uint32_t>(v.size(), 0)};
    amax = std::max(amax, std::fabs(static_cast<double>(x)));
  }
  if (!(tensor_scale > 0) || !std::isfinite(tensor_scale)) return {0x7F, std::vector<uint32_t>(v.size(), 0)};
  const float ratio = f32(f32(amax / 6.0) / static_cast<double>(tensor_scale));
  const uint32_t scale = quantize(ratio, e4m3);
  double s_b = 0;
  for (size_t i = 0; i < e4m3.code.size(); ++i)
    if (e4m3.code[i] == scale) s_b = e4m3.value[i];
  const float d = f32(s_b * tensor_scale);
  OracleBlock out{scale, {}};
  for (float x : v)
    out.codes.push_back(d == 0 ? (std::signbit(x) ? 8u : 0u) : quantize(f32(x / static_cast<double>(d)), e2m1));
  return out;
}

// ---- helpers ----------------------------------------------------------------------------

std::vector<float> floats(const std::vector<uint32_t>& bits) {
  std::vector<float> out;
  for (uint32_t b : bits) out.push_back(as_float(b));
  return out;
}

// Mismatching codes (scale counts as one) of the encoder <Tie, Exp> on the reference blocks.
template <class Tie, class Exp>
size_t mx_block_mismatches() {
  size_t bad = 0;
  for (const testing::BlockVector& v : testing::block_reference().mx_blocks) {
    const BlockFormat f = parse_block_format(v.format);
    const std::vector<float> in = floats(v.inputs);
    std::vector<uint32_t> codes(in.size());
    bad += mx_encode_block<Tie, Exp>(in.data(), static_cast<int>(in.size()), f.element, codes.data()) != v.scale;
    for (size_t i = 0; i < in.size(); ++i) bad += codes[i] != v.codes[i];
  }
  return bad;
}

template <class Tie>
size_t mx_element_mismatches() {
  size_t bad = 0;
  for (const testing::ElementVector& v : testing::block_reference().elements)
    bad += mx_encode_element<Tie>(v.input, v.scale_exp, parse_block_format(v.format).element) != v.code;
  return bad;
}

template <class Tie>
size_t nvfp4_block_mismatches() {
  size_t bad = 0;
  for (const testing::BlockVector& v : testing::block_reference().nvfp4_blocks) {
    const std::vector<float> in = floats(v.inputs);
    std::vector<uint32_t> codes(in.size());
    bad += nvfp4_encode_block<Tie>(in.data(), static_cast<int>(in.size()), as_float(v.tensor_scale), codes.data()) !=
           v.scale;
    for (size_t i = 0; i < in.size(); ++i) bad += codes[i] != v.codes[i];
  }
  return bad;
}

// Random blocks with a wide dynamic range, and blocks made of exact element midpoints (ties).
std::vector<std::vector<float>> oracle_blocks(const std::string& name, int count) {
  std::mt19937 rng(20270121);
  std::uniform_real_distribution<double> unit(-1, 1), expo(-14, 14), centre(-110, 110);
  const Table& t = table_for(name);
  std::vector<std::vector<float>> blocks;
  for (int b = 0; b < count; ++b) {
    std::vector<float> v(32);
    const double c = centre(rng);
    const bool ties = b % 2 == 1;
    for (size_t i = 0; i < v.size(); ++i) {
      if (ties) {  // midpoint of two neighbours, times 2^s for the block's own scale s
        const size_t k = static_cast<size_t>(rng() % (t.value.size() - 1));
        v[i] = static_cast<float>(std::ldexp((t.value[k] + t.value[k + 1]) / 2, static_cast<int>(c)));
        if (rng() & 1) v[i] = -v[i];
      } else {
        v[i] = static_cast<float>(unit(rng) * std::exp2(expo(rng) + c));
      }
    }
    if (ties) v[0] = static_cast<float>(std::ldexp(t.value.back(), static_cast<int>(c)));  // fixes s
    blocks.push_back(v);
  }
  return blocks;
}

uint32_t mx_encode(const std::vector<float>& v, const BlockFormat& f, std::vector<uint32_t>& codes) {
  codes.assign(v.size(), 0xDEADu);
  return mx_encode_block(v.data(), static_cast<int>(v.size()), f.element, codes.data());
}

// ---- against the references -------------------------------------------------------------

TEST(MxElement, EncodeUnderEveryScaleMatchesMlDtypes) {
  ASSERT_GT(testing::block_reference().elements.size(), 5000u);
  EXPECT_EQ(mx_element_mismatches<TiesToEven>(), 0u);
  for (const testing::ElementVector& v : testing::block_reference().elements) {
    const FpFormat e = parse_block_format(v.format).element;
    const uint32_t code = mx_encode_element(v.input, v.scale_exp, e);
    ASSERT_EQ(code, v.code) << v.format << " scale 2^" << v.scale_exp << " input " << std::hex << v.input;
    // Decode gives back code * 2^s exactly: ml_dtypes' value of the same code times 2^s.
    const uint32_t scale = e8m0_from_exponent(v.scale_exp);
    const double want = std::ldexp(static_cast<double>(decode(v.code, e)), v.scale_exp);
    EXPECT_EQ(static_cast<double>(as_float(mx_decode_element(code, scale, e))), want);
  }
}

TEST(MxBlock, EncodeMatchesMlDtypesReference) {
  ASSERT_EQ(testing::block_reference().mx_blocks.size(), 5u * 26u);
  EXPECT_EQ((mx_block_mismatches<TiesToEven, OcpFloorExponent>()), 0u);
}

TEST(MxBlock, EncodeMatchesTheOracle) {
  for (const NamedBlockFormat& n : kBlockFormats) {
    if (n.format.scale != ScaleType::kE8M0) continue;
    size_t blocks = 0;
    for (const std::vector<float>& v : oracle_blocks(std::string(n.name), 400)) {
      std::vector<uint32_t> codes;
      const OracleBlock want = oracle_mx(v, std::string(n.name));
      ASSERT_EQ(mx_encode(v, n.format, codes), want.scale) << n.name << " block " << blocks;
      ASSERT_EQ(codes, want.codes) << n.name << " block " << blocks;
      ++blocks;
    }
    // and the reference blocks, edge cases included
    for (const testing::BlockVector& r : testing::block_reference().mx_blocks) {
      if (r.format != n.name) continue;
      const OracleBlock want = oracle_mx(floats(r.inputs), r.format);
      EXPECT_EQ(want.scale, r.scale) << "the oracle and ml_dtypes disagree: " << r.format;
      EXPECT_EQ(want.codes, r.codes) << r.format;
    }
  }
}

TEST(Nvfp4Block, EncodeMatchesNumpyReferenceAndTheOracle) {
  const auto& ref = testing::block_reference().nvfp4_blocks;
  ASSERT_GT(ref.size(), 150u);
  EXPECT_EQ(nvfp4_block_mismatches<TiesToEven>(), 0u);
  for (const testing::BlockVector& r : ref) {
    const OracleBlock want = oracle_nvfp4(floats(r.inputs), as_float(r.tensor_scale));
    EXPECT_EQ(want.scale, r.scale) << "the oracle and numpy disagree";
    EXPECT_EQ(want.codes, r.codes);
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1, 1), expo(-10, 10), centre(-30, 30);
  for (int b = 0; b < 2000; ++b) {
    std::vector<float> v(16);
    const double c = centre(rng);
    for (float& x : v) x = static_cast<float>(unit(rng) * std::exp2(expo(rng) + c));
    const float ts = nvfp4_tensor_scale_from_amax(static_cast<float>(std::exp2(c + 10 + (b % 5))));
    std::vector<uint32_t> codes(16);
    const OracleBlock want = oracle_nvfp4(v, ts);
    ASSERT_EQ(nvfp4_encode_block(v.data(), 16, ts, codes.data()), want.scale) << b;
    ASSERT_EQ(codes, want.codes) << b;
  }
}

// ---- edge cases, worked out by hand -------------------------------------------------------

TEST(MxBlock, AllZeroBlockGetsTheSmallestScaleAndKeepsSigns) {
  std::vector<float> v(32, 0.0f);
  v[3] = -0.0f;
  std::vector<uint32_t> codes;
  EXPECT_EQ(mx_encode(v, kMxfp4, codes), 0u);  // 2^-127, as OCP's reference code
  for (size_t i = 0; i < v.size(); ++i) EXPECT_EQ(codes[i], i == 3 ? 0x8u : 0u);
  std::vector<float> back(32);
  mx_decode_block(0, codes.data(), 32, kMxfp4.element, back.data());
  EXPECT_TRUE(std::signbit(back[3]));
  EXPECT_EQ(back[0], 0.0f);
}

TEST(MxBlock, NanOrInfMakesTheScaleNanAndEveryValueNan) {
  for (float special : {kNaN, kInf, -kInf}) {
    for (const BlockFormat& f : {kMxfp4, kMxfp6E2M3, kMxfp6E3M2, kMxfp8E4M3, kMxfp8E5M2}) {
      std::vector<float> v(32, 1.0f);
      v[17] = special;
      std::vector<uint32_t> codes;
      ASSERT_EQ(mx_encode(v, f, codes), kE8M0Nan);
      for (uint32_t c : codes) EXPECT_EQ(c, 0u);
      std::vector<float> back(32);
      mx_decode_block(kE8M0Nan, codes.data(), 32, f.element, back.data());
      for (float x : back) EXPECT_TRUE(std::isnan(x));
    }
  }
}

TEST(MxBlock, ScaleFollowsTheFloorOfLog2OfAmax) {
  std::vector<uint32_t> codes;
  // MXFP4 (emax 2): amax 6 -> floor(log2 6) = 2 -> X = 2^0
  EXPECT_EQ(mx_encode({6.0f, 0.5f, -3.0f}, kMxfp4, codes), 127u);
  EXPECT_EQ(codes, (std::vector<uint32_t>{0x7, 0x1, 0xD}));
  // amax exactly a power of two: 4 -> X = 2^0, 4 is code 0x6; 4 - ulp -> X = 2^-1, 3.99.. / 0.5 = 7.99.. saturates
  EXPECT_EQ(mx_encode({4.0f}, kMxfp4, codes), 127u);
  EXPECT_EQ(codes[0], 0x6u);
  EXPECT_EQ(mx_encode({std::nextafter(4.0f, 0.0f)}, kMxfp4, codes), 126u);
  EXPECT_EQ(codes[0], 0x7u);  // 6 * 2^-1 = 3: the block's amax loses 25%, as OCP's rule does
  // amax overflowing the element range after scaling: 7 -> X = 1, 7 saturates to 6
  EXPECT_EQ(mx_encode({7.0f, 1.0f}, kMxfp4, codes), 127u);
  EXPECT_EQ(codes[0], 0x7u);
  // MXFP8 E4M3 (emax 8): amax 448 -> X = 2^0; 480 = 1.875 * 2^8 -> X = 1, saturates to 448
  EXPECT_EQ(mx_encode({480.0f}, kMxfp8E4M3, codes), 127u);
  EXPECT_EQ(codes[0], 0x7Eu);
  // MXFP8 E5M2 (emax 15): amax 1 -> X = 2^-15
  EXPECT_EQ(mx_encode({1.0f}, kMxfp8E5M2, codes), 112u);
  EXPECT_EQ(codes[0], 0x78u);  // 2^15 in E5M2: exponent field 30
}

TEST(MxBlock, ScaleClampsAtTheE8M0Minimum) {
  std::vector<uint32_t> codes;
  // MXFP4: amax 2^-125 -> exponent -127 exactly: code 0, no clamp; the element is 4 (0x6)
  EXPECT_EQ(mx_encode({std::ldexp(1.0f, -125)}, kMxfp4, codes), 0u);
  EXPECT_EQ(codes[0], 0x6u);
  // amax 2^-126 -> -128, clamped to -127: the element is 2 (0x4)
  EXPECT_EQ(mx_encode({std::ldexp(1.0f, -126)}, kMxfp4, codes), 0u);
  EXPECT_EQ(codes[0], 0x4u);
  // FP32 subnormals only: MXFP8 E5M2, 2^-140 / 2^-127 = 2^-13, an E5M2 normal: exact
  EXPECT_EQ(mx_encode({std::ldexp(1.0f, -140), -std::ldexp(3.0f, -149)}, kMxfp8E5M2, codes), 0u);
  EXPECT_EQ(codes[0], 0x08u);  // 2^-13: exponent field 2
  EXPECT_EQ(codes[1], 0x80u);  // 3 * 2^-22 is below half of E5M2's 2^-16: -0
  // MXFP4 on subnormals: 2^-140 / 2^-127 = 2^-13 is below 0.25: zero
  EXPECT_EQ(mx_encode({std::ldexp(1.0f, -140)}, kMxfp4, codes), 0u);
  EXPECT_EQ(codes[0], 0u);
}

TEST(MxBlock, LargestFp32GivesTheLargestScaleWithoutClamping) {
  std::vector<uint32_t> codes;
  const float max = std::numeric_limits<float>::max();
  for (const BlockFormat& f : {kMxfp4, kMxfp6E2M3, kMxfp6E3M2, kMxfp8E4M3, kMxfp8E5M2}) {
    const uint32_t scale = mx_encode({max, -max}, f, codes);
    EXPECT_EQ(e8m0_exponent(scale), 127 - largest_normal_exponent(f.element));
    EXPECT_EQ(codes[0], f.element.max_finite_magnitude());  // saturated
    std::vector<float> back(2);
    mx_decode_block(scale, codes.data(), 2, f.element, back.data());
    EXPECT_TRUE(std::isfinite(back[0]) && back[0] <= max && back[1] == -back[0]);
  }
  // A code pair no encoder writes: 6 * 2^127 is beyond FP32 and decodes to Inf.
  EXPECT_EQ(as_float(mx_decode_element(0x7, 254, kE2M1Fn)), kInf);
  EXPECT_EQ(as_float(mx_decode_element(0xF, 254, kE2M1Fn)), -kInf);
}

TEST(MxBlock, ElementSpecialCodesDecodeUnderAFiniteScale) {
  EXPECT_TRUE(std::isnan(as_float(mx_decode_element(0x7F, 127, kE4M3Fn))));
  EXPECT_EQ(as_float(mx_decode_element(0x7C, 120, kE5M2)), kInf);
  EXPECT_EQ(as_float(mx_decode_element(0x01, 0, kE5M2)), std::ldexp(1.0f, -143));  // subnormal, exact
}

TEST(MxBlock, PartialLastBlockIsScaledOnItsOwnValues) {
  std::vector<float> v(33, 100.0f);
  v[32] = 0.75f;
  std::vector<uint8_t> elements(kMxfp4.element_bytes(v.size())), scales(kMxfp4.block_count(v.size()));
  ASSERT_EQ(elements.size(), 17u);
  ASSERT_EQ(scales.size(), 2u);
  encode_blocks(v.data(), v.size(), kMxfp4, 1.0f, elements.data(), scales.data());
  EXPECT_EQ(scales[0], 127u + 4u);  // 100: floor(log2) 6 - 2
  EXPECT_EQ(scales[1], 127u - 3u);  // 0.75: -1 - 2
  EXPECT_EQ(elements[16], 0x7u);    // 0.75 / 2^-3 = 6 (code 0x7), the pad nibble zero
  std::vector<float> back(v.size());
  decode_blocks(elements.data(), scales.data(), v.size(), kMxfp4, 1.0f, back.data());
  EXPECT_EQ(back[32], 0.75f);
  EXPECT_EQ(back[0], 96.0f);  // 100 / 16 = 6.25 -> 6
}

TEST(Nvfp4Block, ScaleRuleAndTensorScale) {
  EXPECT_EQ(nvfp4_tensor_scale_from_amax(2688.0f), 1.0f);
  EXPECT_EQ(nvfp4_tensor_scale_from_amax(0.0f), 1.0f);
  EXPECT_EQ(nvfp4_tensor_scale_from_amax(1e-40f), std::ldexp(1.0f, -126));
  const float t[] = {1.0f, -5376.0f, kNaN, kInf};
  EXPECT_EQ(nvfp4_tensor_scale(t, 4), 2.0f);  // non-finite values are left out of amax
  std::vector<uint32_t> codes(16);
  std::vector<float> v(16, 0.0f);
  v[0] = 2688.0f;
  v[1] = -6.0f;
  // s_t = 1: amax / 6 = 448, the largest E4M3 (0x7E); D = 448; -6 / 448 -> 0.0134 -> -0 (0x8)
  EXPECT_EQ(nvfp4_encode_block(v.data(), 16, 1.0f, codes.data()), 0x7Eu);
  EXPECT_EQ(codes[0], 0x7u);
  EXPECT_EQ(codes[1], 0x8u);
  // amax 6 with s_t = 1: s_b = 1 (0x38), the elements are E2M1 values themselves
  v[0] = 6.0f;
  v[1] = -1.5f;
  EXPECT_EQ(nvfp4_encode_block(v.data(), 16, 1.0f, codes.data()), 0x38u);
  EXPECT_EQ(codes[0], 0x7u);
  EXPECT_EQ(codes[1], 0xBu);
  std::vector<float> back(16);
  nvfp4_decode_block(0x38, codes.data(), 16, 1.0f, back.data());
  EXPECT_EQ(back[0], 6.0f);
  EXPECT_EQ(back[1], -1.5f);
  // a block far below its tensor: the scale rounds to zero and only signed zeros remain
  v[0] = 1.0f;
  v[1] = -1.0f;
  EXPECT_EQ(nvfp4_encode_block(v.data(), 16, 1e6f, codes.data()), 0x00u);
  EXPECT_EQ(codes[0], 0x0u);
  EXPECT_EQ(codes[1], 0x8u);
  // NaN or Inf in the block, or a tensor scale that is not positive and finite: NaN scale
  for (float ts : {1.0f, 0.0f, -1.0f, kNaN, kInf}) {
    v[5] = ts == 1.0f ? kInf : 0.0f;
    EXPECT_EQ(nvfp4_encode_block(v.data(), 16, ts, codes.data()), kNvfp4NanScale) << ts;
    nvfp4_decode_block(kNvfp4NanScale, codes.data(), 16, 1.0f, back.data());
    for (float x : back) EXPECT_TRUE(std::isnan(x));
  }
}

TEST(BlockPack, EncodeBlocksRoundTripsThroughBytesForEveryFormat) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1, 1), expo(-20, 20);
  for (const NamedBlockFormat& n : kBlockFormats) {
    for (size_t count : {size_t{1}, size_t{15}, size_t{16}, size_t{17}, size_t{32}, size_t{33}, size_t{100}}) {
      std::vector<float> v(count);
      for (float& x : v) x = static_cast<float>(unit(rng) * std::exp2(expo(rng)));
      const float ts = nvfp4_tensor_scale(v.data(), v.size());
      std::vector<uint8_t> elements(n.format.element_bytes(count), 0xAB), scales(n.format.block_count(count));
      encode_blocks(v.data(), count, n.format, ts, elements.data(), scales.data());
      std::vector<float> back(count);
      decode_blocks(elements.data(), scales.data(), count, n.format, ts, back.data());
      // the same as encoding and decoding each block on its own
      const size_t b = static_cast<size_t>(n.format.block_size);
      for (size_t start = 0; start < count; start += b) {
        const int k = static_cast<int>(std::min(b, count - start));
        uint32_t codes[kMaxBlockSize];
        float want[kMaxBlockSize];
        const uint32_t scale = encode_block(v.data() + start, k, n.format, ts, codes);
        EXPECT_EQ(scale, scales[start / b]) << n.name;
        decode_block(scale, codes, k, n.format, ts, want);
        for (int i = 0; i < k; ++i) EXPECT_EQ(as_bits(back[start + i]), as_bits(want[i])) << n.name << " " << count;
      }
    }
  }
}

// ---- mutation check ---------------------------------------------------------------------

struct TiesAway {
  static constexpr bool round_up_on_tie(bool) { return true; }
};
struct CeilExponent {  // ceil(log2 amax): a scale one binade too large unless amax is 2^k
  static constexpr int amax_exponent(uint32_t amax_bits) {
    const bool power_of_two = (amax_bits & 0x7FFFFFu) == 0 && (amax_bits >> 23) != 0;
    return floor_log2_fp32(amax_bits) + (power_of_two ? 0 : 1);
  }
};
struct ExponentMinusOne {  // one binade too small: the largest values saturate
  static constexpr int amax_exponent(uint32_t amax_bits) { return floor_log2_fp32(amax_bits) - 1; }
};

TEST(BlockConvertCanFail, WrongTieRuleOrScaleExponentIsCaught) {
  EXPECT_GT(mx_element_mismatches<TiesAway>(), 100u) << "the element vectors missed ties away";
  EXPECT_GT((mx_block_mismatches<TiesAway, OcpFloorExponent>()), 0u) << "the MX blocks missed ties away";
  EXPECT_GT((mx_block_mismatches<TiesToEven, CeilExponent>()), 50u) << "the MX blocks missed ceil(log2)";
  EXPECT_GT((mx_block_mismatches<TiesToEven, ExponentMinusOne>()), 50u) << "the MX blocks missed a -1";
  EXPECT_GT(nvfp4_block_mismatches<TiesAway>(), 0u) << "the NVFP4 blocks missed ties away";
  // and the oracle catches them on its own blocks
  for (const NamedBlockFormat& n : kBlockFormats) {
    if (n.format.scale != ScaleType::kE8M0) continue;
    size_t ties = 0, ceil = 0;
    for (const std::vector<float>& v : oracle_blocks(std::string(n.name), 40)) {
      const OracleBlock want = oracle_mx(v, std::string(n.name));
      std::vector<uint32_t> a(v.size()), c(v.size());
      mx_encode_block<TiesAway>(v.data(), 32, n.format.element, a.data());
      ceil += mx_encode_block<TiesToEven, CeilExponent>(v.data(), 32, n.format.element, c.data()) != want.scale;
      ties += a != want.codes;
    }
    EXPECT_GT(ties, 0u) << n.name;
    EXPECT_GT(ceil, 0u) << n.name;
  }
}

}  // namespace
}  // namespace vapr::core
