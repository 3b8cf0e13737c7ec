// Lane packing of FPn codes into 32-bit words (DESIGN.md "Packing").
//
// A word holds k = floor(32 / width) codes; lane i occupies bits [i*width, (i+1)*width), so
// lane 0 is in the least significant bits, and the 32 - k*width high bits are zero. A tensor
// is packed in its flattened memory order, so no code straddles two words.
#pragma once

#include <cstddef>
#include <cstdint>

#include "vapr/core/convert.h"
#include "vapr/core/fp_format.h"
#include "vapr/core/host_device.h"

namespace vapr::core {

/// Words needed for `count` codes of `format`.
VAPR_HD constexpr size_t packed_word_count(size_t count, const FpFormat& format) {
  const size_t k = static_cast<size_t>(format.values_per_word());
  return (count + k - 1) / k;
}

/// Bytes a tensor of `count` values occupies when stored in `format`.
VAPR_HD constexpr size_t packed_bytes(size_t count, const FpFormat& format) {
  return packed_word_count(count, format) * 4;
}

/// Packs codes[0..n) (n <= values_per_word) into one word; unused lanes are zero.
VAPR_HD constexpr uint32_t pack_word(const uint32_t* codes, int n, const FpFormat& format) {
  uint32_t word = 0;
  const int w = format.width();
  for (int lane = 0; lane < n; ++lane) word |= (codes[lane] & format.code_mask()) << (lane * w);
  return word;
}

/// Lane `lane` of a packed word.
VAPR_HD constexpr uint32_t unpack_lane(uint32_t word, int lane, const FpFormat& format) {
  return (word >> (lane * format.width())) & format.code_mask();
}

/// Packs codes[0..count) into words[0..packed_word_count(count)).
VAPR_HD inline void pack_codes(const uint32_t* codes, size_t count, const FpFormat& format, uint32_t* words) {
  const size_t k = static_cast<size_t>(format.values_per_word());
  for (size_t i = 0, word = 0; i < count; i += k, ++word) {
    const size_t n = count - i < k ? count - i : k;
    words[word] = pack_word(codes + i, static_cast<int>(n), format);
  }
}

/// Unpacks codes[0..count) from words.
VAPR_HD inline void unpack_codes(const uint32_t* words, size_t count, const FpFormat& format, uint32_t* codes) {
  const size_t k = static_cast<size_t>(format.values_per_word());
  for (size_t i = 0; i < count; ++i) codes[i] = unpack_lane(words[i / k], static_cast<int>(i % k), format);
}

/// Encodes and packs values[0..count) (round to the format's rule; `random_words` may be
/// null unless the format rounds stochastically, then it holds one word per value).
VAPR_HD inline void encode_packed(const float* values, size_t count, const FpFormat& format,
                                  const uint32_t* random_words, uint32_t* words) {
  const size_t k = static_cast<size_t>(format.values_per_word());
  const int w = format.width();
  for (size_t i = 0, word = 0; i < count; i += k, ++word) {
    uint32_t packed = 0;
    for (size_t lane = 0; lane < k && i + lane < count; ++lane) {
      const uint32_t r = random_words ? random_words[i + lane] : 0u;
      packed |= encode(values[i + lane], format, r) << (lane * w);
    }
    words[word] = packed;
  }
}

/// Unpacks and decodes values[0..count).
VAPR_HD inline void decode_packed(const uint32_t* words, size_t count, const FpFormat& format, float* values) {
  const size_t k = static_cast<size_t>(format.values_per_word());
  for (size_t i = 0; i < count; ++i)
    values[i] = decode(unpack_lane(words[i / k], static_cast<int>(i % k), format), format);
}

}  // namespace vapr::core
