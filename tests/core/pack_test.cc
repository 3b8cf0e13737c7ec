// Lane packing: k = floor(32 / width) lanes, lane 0 lowest, unused high bits zero.
#include "vapr/core/pack.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "vapr/core/catalog.h"

namespace vapr::core {
namespace {

TEST(Pack, LaneOrderAndUnusedBits) {
  const FpFormat f = kE3M2Fn;  // 6 bits: 5 lanes, top 2 bits unused
  const uint32_t codes[5] = {0x01, 0x02, 0x03, 0x3F, 0x20};
  const uint32_t word = pack_word(codes, 5, f);
  EXPECT_EQ(word, 0x01u | 0x02u << 6 | 0x03u << 12 | 0x3Fu << 18 | 0x20u << 24);
  EXPECT_EQ(word >> 30, 0u);
  for (int lane = 0; lane < 5; ++lane) EXPECT_EQ(unpack_lane(word, lane, f), codes[lane]);
}

TEST(Pack, PartialLastWordIsZeroFilled) {
  const FpFormat f = kE2M1Fn;
  std::vector<uint32_t> codes = {0xF, 0xF, 0xF};
  std::vector<uint32_t> words(packed_word_count(codes.size(), f), 0xDEADBEEF);
  pack_codes(codes.data(), codes.size(), f, words.data());
  ASSERT_EQ(words.size(), 1u);
  EXPECT_EQ(words[0], 0xFFFu);
}

TEST(Pack, RandomArraysRoundTripForEveryCatalogFormat) {
  std::mt19937 rng(3);
  for (const NamedFormat& n : kCatalog) {
    for (size_t count : {size_t{1}, size_t{7}, size_t{64}, size_t{1001}}) {
      std::vector<float> values(count);
      std::normal_distribution<float> normal(0.0f, 4.0f);
      for (float& v : values) v = normal(rng);
      std::vector<uint32_t> words(packed_word_count(count, n.format));
      encode_packed(values.data(), count, n.format, nullptr, words.data());
      std::vector<float> back(count);
      decode_packed(words.data(), count, n.format, back.data());
      std::vector<uint32_t> codes(count), unpacked(count);
      for (size_t i = 0; i < count; ++i) codes[i] = encode(values[i], n.format);
      unpack_codes(words.data(), count, n.format, unpacked.data());
      for (size_t i = 0; i < count; ++i) {
        ASSERT_EQ(unpacked[i], codes[i]) << n.name << " i=" << i;
        ASSERT_EQ(back[i], round_trip(values[i], n.format)) << n.name;
      }
      const int used = n.format.values_per_word() * n.format.width();
      if (used < 32) {
        for (uint32_t w : words) ASSERT_EQ(w >> used, 0u) << n.name;
      }
    }
  }
}

TEST(Pack, BytesFollowTheTrafficRule) {
  // Widths 7..8, 9..10, 11..16 and 17..32 cost the same as 8, 10, 16 and 32.
  auto bytes = [](int e, int m) { return packed_bytes(1200, default_format_for(e, m)); };
  EXPECT_EQ(bytes(2, 1), 1200u / 8 * 4);
  EXPECT_EQ(bytes(3, 3), bytes(4, 3));                // 7 bits as 8
  EXPECT_EQ(bytes(4, 4), bytes(5, 4));                // 9 bits as 10
  EXPECT_EQ(bytes(5, 7), packed_bytes(1200, kFp16));  // 13 bits as 16
  EXPECT_EQ(bytes(8, 10), packed_bytes(1200, kFp32));
}

}  // namespace
}  // namespace vapr::core
