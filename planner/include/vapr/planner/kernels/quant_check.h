// Inputs and checksums of the fake-quant equality check (GPU fake-quant == format library on
// >= 2^28 inputs per format). Both sides generate the same inputs from an index and reduce
// the outputs' bit patterns to per-chunk sums, so a GPU run of 2^28 conversions is compared
// with the host library without moving 1 GiB per format; a mismatching chunk is then
// re-run element by element to name the first bad input.
#pragma once

#include <cstdint>

#include "vapr/planner/kernels/storage.h"

namespace vapr::planner {

VAPR_HD VAPR_FORCEINLINE uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// Input i: the top bits walk every pattern of 32 - shift bits, the low bits are hashed, so
/// 2^28 inputs with shift 4 reach every exponent, sign, NaN, Inf and subnormal region.
VAPR_HD VAPR_FORCEINLINE uint32_t quant_check_input(uint64_t i, int shift) {
  const uint32_t low = shift > 0 ? static_cast<uint32_t>(splitmix64(i)) & ((1u << shift) - 1u) : 0u;
  return (static_cast<uint32_t>(i) << shift) | low;
}

/// Contribution of input i's output bits to its chunk's sum.
VAPR_HD VAPR_FORCEINLINE uint64_t quant_check_term(uint64_t i, uint32_t out_bits) {
  return splitmix64((i << 32) ^ out_bits);
}

/// The fake-quant output bits of input bits `in` (what a fake-quant store writes).
VAPR_HD VAPR_FORCEINLINE uint32_t quant_check_output(uint32_t in, const core::FpFormat& format) {
  return core::detail::bits_from_float(fake_quantize(core::detail::float_from_bits(in), format, 0u));
}

}  // namespace vapr::planner
