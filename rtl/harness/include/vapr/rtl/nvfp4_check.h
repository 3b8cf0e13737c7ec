// The NVFP4 quantiser (vapr_nvfp4_quant in vapr_verif_nvfp4_top) against vapr::core on random
// blocks. NVFP4 has no fixed-scale exhaustive run as the OCP MX units do: its block scale is
// E4M3(amax / 6 / s_t), so it depends on the tensor scale s_t and on every element's value, not
// on an exponent field alone. Instead, blocks come in batches of 8 that share one tensor scale
// (one tensor, the units take s_t as a register), in five families cycled batch by batch:
//   0 binade     elements within +-6 binades of a random one, s_t as core derives it;
//   1 far scale  the same, s_t multiplied by 2^-20 .. 2^20, which drives the block scale to
//                E4M3's saturation, its subnormals or zero;
//   2 any scale  random elements, s_t any positive FP32 value (subnormal too), now and then
//                negative, zero, Inf or NaN (NaN blocks);
//   3 specials   random elements, a third of them FP32 subnormals, some NaN and Inf;
//   4 ties       elements at, and one FP32 ulp beside, D times every E2M1 value and decision
//                point (D the block's decode scale), where FP32 rounds the quotient onto a
//                point and E2M1's own tie rule decides: the double rounding of the recipe.
// Batch k draws from its own generator (seed, k), so the blocks do not depend on the threads.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace vapr::rtl {

inline constexpr std::array<const char*, 5> kNvfp4Families = {"binade", "far scale", "any scale", "specials", "ties"};
inline constexpr int kNvfp4BatchBlocks = 8;

/// One test block (16 FP32 bit patterns) of `family`, and its tensor scale: `tensor_scale`
/// when non-zero (a batch's later blocks share the first one's), else the family's own.
struct Nvfp4TestBlock {
  std::vector<uint32_t> values;
  float tensor_scale = 1;
};
Nvfp4TestBlock nvfp4_test_block(std::mt19937_64& rng, int family, float tensor_scale = 0);

/// E2M1 of the exact quotient V / D rounded once (double precision; D positive and finite):
/// the rule the tie family must tell apart from the recipe's FP32 quotient then E2M1.
uint32_t nvfp4_single_rounding_code(uint32_t value_bits, float decode_scale);

struct Nvfp4RandomCheck {
  uint64_t blocks = 0;
  uint64_t mismatches = 0;  ///< blocks whose scale or any code differs from vapr::core
  std::array<uint64_t, kNvfp4Families.size()> family_blocks{};
  uint64_t tie_elements = 0;                  ///< tie-family elements under a positive finite D
  uint64_t single_rounding_differs = 0;       ///< of those, where rounding once gives another code
  std::vector<std::string> first_mismatches;  ///< up to 8, each the block and both results
  double seconds = 0;
};

/// Checks `blocks` blocks (rounded up to whole batches) on `threads` models; `progress(done,
/// total)` is called from the calling thread about every second.
Nvfp4RandomCheck check_nvfp4_random(uint64_t blocks, int threads, uint64_t seed,
                                    const std::function<void(uint64_t, uint64_t)>& progress = {});

}  // namespace vapr::rtl
