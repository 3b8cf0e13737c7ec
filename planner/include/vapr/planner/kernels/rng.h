// Counter-based random numbers shared by host and device (DESIGN.md "Policies").
//
// Philox4x32-10 (Salmon et al., "Parallel random numbers: as easy as 1, 2, 3", SC'11): the
// output is a pure function of a 128-bit counter and a 64-bit key, so any thread on the GPU
// and any loop iteration on the CPU draws the same numbers for the same (key, counter). The
// planner keys it by the run's seed and counts by (purpose, item, element, iteration), which
// makes seeds and stochastic-rounding bits reproducible across backends.
#pragma once

#include <cstdint>

#include "vapr/core/host_device.h"

namespace vapr::planner {

struct Philox4 {
  uint32_t v[4];
};

namespace detail {
VAPR_HD VAPR_FORCEINLINE void mul_hi_lo(uint32_t a, uint32_t b, uint32_t* hi, uint32_t* lo) {
#if defined(__CUDA_ARCH__)
  *hi = __umulhi(a, b);
  *lo = a * b;
#else
  const uint64_t p = uint64_t{a} * b;
  *hi = static_cast<uint32_t>(p >> 32);
  *lo = static_cast<uint32_t>(p);
#endif
}
}  // namespace detail

/// Philox4x32 with 10 rounds; matches Random123's philox4x32_10 known-answer vectors.
VAPR_HD inline Philox4 philox4x32_10(Philox4 ctr, uint32_t key0, uint32_t key1) {
  constexpr uint32_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;
  constexpr uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    uint32_t hi0, lo0, hi1, lo1;
    detail::mul_hi_lo(kM0, ctr.v[0], &hi0, &lo0);
    detail::mul_hi_lo(kM1, ctr.v[2], &hi1, &lo1);
    ctr = {{hi1 ^ ctr.v[1] ^ key0, lo1, hi0 ^ ctr.v[3] ^ key1, lo0}};
    key0 += kW0;
    key1 += kW1;
  }
  return ctr;
}

/// Purposes that separate the planner's random streams (the counter's word 3).
enum class RandomStream : uint32_t {
  kSeeds = 1,               ///< initial joint configurations
  kStochasticRounding = 2,  ///< random words for Rounding::kStochastic stores
  kTest = 99,               ///< test inputs
};

/// One 32-bit word of stream `stream`, for element `index` at step `step`, under `seed`.
VAPR_HD inline uint32_t random_word(uint64_t seed, RandomStream stream, uint32_t index, uint32_t step) {
  const Philox4 out = philox4x32_10({{index, step, 0u, static_cast<uint32_t>(stream)}}, static_cast<uint32_t>(seed),
                                    static_cast<uint32_t>(seed >> 32));
  return out.v[0];
}

/// A float uniform in [0, 1) from the top 24 bits of a word (exact in FP32).
VAPR_HD VAPR_FORCEINLINE float uniform01(uint32_t word) { return static_cast<float>(word >> 8) * (1.0f / 16777216.0f); }

}  // namespace vapr::planner
