// FP32 values and their bit patterns, for tests that feed RTL models (which take bits).
#pragma once

#include <bit>
#include <cstdint>

namespace vapr::test {

inline uint32_t bits_of(float f) { return std::bit_cast<uint32_t>(f); }
inline float float_of(uint32_t b) { return std::bit_cast<float>(b); }

}  // namespace vapr::test
