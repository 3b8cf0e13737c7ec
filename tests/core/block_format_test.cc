// Block formats: the table of block_format.h (true bits per value, scales included), the bytes
// a tensor occupies (partial last block, NVFP4's tensor scale) and the dense element stream.
#include "vapr/core/block_format.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "vapr/core/block_convert.h"

namespace vapr::core {
namespace {

TEST(BlockFormat, BitsPerValueIncludeTheScale) {
  EXPECT_EQ(kMxfp4.bits_per_value(), 4.25);  // 4 + 8/32
  EXPECT_EQ(kMxfp6E2M3.bits_per_value(), 6.25);
  EXPECT_EQ(kMxfp6E3M2.bits_per_value(), 6.25);
  EXPECT_EQ(kMxfp8E4M3.bits_per_value(), 8.25);
  EXPECT_EQ(kMxfp8E5M2.bits_per_value(), 8.25);
  EXPECT_EQ(kNvfp4.bits_per_value(), 4.5);  // 4 + 8/16
  for (const NamedBlockFormat& n : kBlockFormats) {
    EXPECT_TRUE(n.format.element.is_valid()) << n.name;
    EXPECT_EQ(n.format.element.overflow, Overflow::kSaturate) << n.name;
    EXPECT_EQ(n.format.element.rounding, Rounding::kNearestEven) << n.name;
    EXPECT_LE(n.format.block_size, kMaxBlockSize) << n.name;
    EXPECT_EQ(n.format.block_size * n.format.element.width() % 8, 0) << n.name << ": a block fills whole bytes";
  }
  EXPECT_EQ(largest_normal_exponent(kE4M3Fn), 8);
  EXPECT_EQ(largest_normal_exponent(kE5M2), 15);
  EXPECT_EQ(largest_normal_exponent(kE2M3Fn), 2);
  EXPECT_EQ(largest_normal_exponent(kE3M2Fn), 4);
  EXPECT_EQ(largest_normal_exponent(kE2M1Fn), 2);
}

TEST(BlockFormat, PackedBytesCountElementsScalesAndPartialBlocks) {
  EXPECT_EQ(kMxfp4.packed_bytes(0), 0u);
  EXPECT_EQ(kMxfp4.packed_bytes(32), 17u);  // 16 element bytes + 1 scale
  EXPECT_EQ(kMxfp4.packed_bytes(33), 19u);  // 17 (132 bits, last byte half used) + 2 scales
  EXPECT_EQ(kMxfp4.packed_bytes(1), 2u);
  EXPECT_EQ(kMxfp6E3M2.packed_bytes(32), 25u);    // 24 + 1
  EXPECT_EQ(kMxfp6E3M2.packed_bytes(5), 5u);      // 30 bits -> 4 bytes + 1 scale
  EXPECT_EQ(kMxfp8E4M3.packed_bytes(100), 104u);  // 100 + 4 scales
  EXPECT_EQ(kNvfp4.packed_bytes(16), 13u);        // 8 + 1 scale + 4 (the FP32 tensor scale)
  EXPECT_EQ(kNvfp4.packed_bytes(17), 15u);        // 9 + 2 + 4
  // For whole blocks the bytes are bits_per_value * n / 8 (plus NVFP4's tensor scale).
  for (const NamedBlockFormat& n : kBlockFormats) {
    const size_t count = 64u * static_cast<size_t>(n.format.block_size);
    const double want =
        n.format.bits_per_value() * static_cast<double>(count) / 8 + (n.format.has_tensor_scale() ? 4 : 0);
    EXPECT_EQ(static_cast<double>(n.format.packed_bytes(count)), want) << n.name;
  }
}

TEST(BlockFormat, ElementStreamIsDenseLittleEndian) {
  // FP6: element i at bits [6i, 6i + 6); codes straddle bytes.
  const uint32_t codes[4] = {0x3F, 0x01, 0x2A, 0x15};
  uint8_t bytes[3] = {0, 0, 0};
  pack_block_elements(codes, 4, 0, kE3M2Fn, bytes);
  // bits: 111111 | 100000 | 010101 | 101010 (LSB first) -> 0x7F, 0xA0, 0x56
  EXPECT_EQ(bytes[0], 0x7Fu);
  EXPECT_EQ(bytes[1], 0xA0u);
  EXPECT_EQ(bytes[2], 0x56u);
  uint32_t back[4];
  unpack_block_elements(bytes, 4, 0, kE3M2Fn, back);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(back[i], codes[i]);
  // random streams for every element width, starting at an odd element
  std::mt19937 rng(11);
  for (const NamedBlockFormat& n : kBlockFormats) {
    const FpFormat& e = n.format.element;
    std::vector<uint32_t> in(77), out(77);
    for (uint32_t& c : in) c = rng() & e.code_mask();
    std::vector<uint8_t> stream(n.format.element_bytes(78), 0);
    pack_block_elements(in.data(), in.size(), 1, e, stream.data());
    unpack_block_elements(stream.data(), out.size(), 1, e, out.data());
    EXPECT_EQ(in, out) << n.name;
    uint32_t first;
    unpack_block_elements(stream.data(), 1, 0, e, &first);
    EXPECT_EQ(first, 0u) << n.name << ": element 0 was not written";
  }
}

}  // namespace
}  // namespace vapr::core
