// Portability layer for code shared by host C++ and CUDA device code.
//
// Everything in vapr::core that converts numbers is compiled both by g++ for the
// CPU backend, tests and tools, and by nvcc for the planner's kernels. This header
// is the only place that knows the difference.
#pragma once

#include <cstdint>
#include <cstring>

#if defined(__CUDACC__)
#define VAPR_HD __host__ __device__
#define VAPR_FORCEINLINE __forceinline__
#else
#define VAPR_HD
#define VAPR_FORCEINLINE inline __attribute__((always_inline))
#endif

namespace vapr::core::detail {

/// The IEEE 754 binary32 bit pattern of `value`.
VAPR_HD VAPR_FORCEINLINE uint32_t bits_from_float(float value) {
#if defined(__CUDA_ARCH__)
  return __float_as_uint(value);
#else
  uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
#endif
}

/// The float whose IEEE 754 binary32 bit pattern is `bits`.
VAPR_HD VAPR_FORCEINLINE float float_from_bits(uint32_t bits) {
#if defined(__CUDA_ARCH__)
  return __uint_as_float(bits);
#else
  float value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
#endif
}

/// Index of the most significant set bit; `x` must be non-zero.
VAPR_HD VAPR_FORCEINLINE int msb_index(uint32_t x) {
#if defined(__CUDA_ARCH__)
  return 31 - __clz(x);
#else
  return 31 - __builtin_clz(x);
#endif
}

}  // namespace vapr::core::detail
