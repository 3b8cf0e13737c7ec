// External reference conversions; see reference.h.
//
// CUDA's cuda_fp8/fp6/fp4/fp16/bf16 headers implement their host conversions in plain C++,
// so g++ compiles them without a GPU or nvcc. Their decode functions go through half; every
// FP8/FP6/FP4 value is exact in half, and half -> float is exact.
#include "vapr/verify/reference.h"

#include <cstring>

#include "vapr/core/catalog.h"
#include "vapr/core/host_device.h"

#if VAPR_HAVE_CUDA_HEADERS
#include <cuda_bf16.h>
#include <cuda_fp16.h>
#include <cuda_fp4.h>
#include <cuda_fp6.h>
#include <cuda_fp8.h>
#endif

namespace vapr::verify {
namespace {

float as_float(uint32_t bits) { return core::detail::float_from_bits(bits); }
uint32_t as_bits(float f) { return core::detail::bits_from_float(f); }

// _Float16 exists where the compiler defines __FLT16_MAX__ (GCC 12 on x86-64; clang 14 only
// with AVX512-FP16).
#if defined(__FLT16_MAX__)
#define VAPR_HAVE_FLOAT16 1
uint32_t gcc_float16_encode(uint32_t bits) {
  const _Float16 h = static_cast<_Float16>(as_float(bits));
  uint16_t code;
  std::memcpy(&code, &h, 2);
  return code;
}
uint32_t gcc_float16_decode(uint32_t code) {
  const uint16_t c = static_cast<uint16_t>(code);
  _Float16 h;
  std::memcpy(&h, &c, 2);
  return as_bits(static_cast<float>(h));
}
#else
#define VAPR_HAVE_FLOAT16 0
#endif

#if VAPR_HAVE_CUDA_HEADERS
uint32_t half_raw_to_fp32(__half_raw raw) { return as_bits(__half2float(__half(raw))); }

template <__nv_saturation_t kSat, __nv_fp8_interpretation_t kKind>
uint32_t cuda_fp8_encode(uint32_t bits) {
  return __nv_cvt_float_to_fp8(as_float(bits), kSat, kKind);
}
template <__nv_fp8_interpretation_t kKind>
uint32_t cuda_fp8_decode(uint32_t code) {
  return half_raw_to_fp32(__nv_cvt_fp8_to_halfraw(static_cast<__nv_fp8_storage_t>(code), kKind));
}
template <__nv_fp6_interpretation_t kKind, cudaRoundMode kRound>
uint32_t cuda_fp6_encode(uint32_t bits) {
  return __nv_cvt_float_to_fp6(as_float(bits), kKind, kRound);
}
template <__nv_fp6_interpretation_t kKind>
uint32_t cuda_fp6_decode(uint32_t code) {
  return half_raw_to_fp32(__nv_cvt_fp6_to_halfraw(static_cast<__nv_fp6_storage_t>(code), kKind));
}
template <cudaRoundMode kRound>
uint32_t cuda_fp4_encode(uint32_t bits) {
  return __nv_cvt_float_to_fp4(as_float(bits), __NV_E2M1, kRound);
}
uint32_t cuda_fp4_decode(uint32_t code) {
  return half_raw_to_fp32(__nv_cvt_fp4_to_halfraw(static_cast<__nv_fp4_storage_t>(code), __NV_E2M1));
}
uint32_t cuda_half_encode(uint32_t bits) { return __half_raw(__float2half_rn(as_float(bits))).x; }
uint32_t cuda_half_decode(uint32_t code) {
  __half_raw raw;
  raw.x = static_cast<unsigned short>(code);
  return half_raw_to_fp32(raw);
}
uint32_t cuda_bf16_encode(uint32_t bits) { return __nv_bfloat16_raw(__float2bfloat16_rn(as_float(bits))).x; }
uint32_t cuda_bf16_decode(uint32_t code) {
  __nv_bfloat16_raw raw;
  raw.x = static_cast<unsigned short>(code);
  return as_bits(__bfloat162float(__nv_bfloat16(raw)));
}
#endif

bool same_format(const core::FpFormat& a, const core::FpFormat& b) { return a == b; }

core::FpFormat with(core::FpFormat f, core::Overflow o) {
  f.overflow = o;
  return f;
}
core::FpFormat with(core::FpFormat f, core::Rounding r) {
  f.rounding = r;
  return f;
}

}  // namespace

bool have_cuda_host_references() { return VAPR_HAVE_CUDA_HEADERS != 0; }
bool have_compiler_float16() { return VAPR_HAVE_FLOAT16 != 0; }

std::vector<Reference> external_references(const core::FpFormat& f) {
  using core::Overflow;
  using core::Rounding;
  std::vector<Reference> refs;
#if VAPR_HAVE_FLOAT16
  if (same_format(f, core::kFp16)) refs.push_back({"gcc:_Float16", gcc_float16_encode, gcc_float16_decode});
#endif
#if VAPR_HAVE_CUDA_HEADERS
  if (same_format(f, core::kE4M3Fn))
    refs.push_back({"cuda:__nv_cvt_float_to_fp8(SATFINITE,E4M3)", cuda_fp8_encode<__NV_SATFINITE, __NV_E4M3>,
                    cuda_fp8_decode<__NV_E4M3>});
  if (same_format(f, with(core::kE4M3Fn, Overflow::kInfOrNan)))
    refs.push_back(
        {"cuda:__nv_cvt_float_to_fp8(NOSAT,E4M3)", cuda_fp8_encode<__NV_NOSAT, __NV_E4M3>, cuda_fp8_decode<__NV_E4M3>});
  if (same_format(f, core::kE5M2))
    refs.push_back({"cuda:__nv_cvt_float_to_fp8(SATFINITE,E5M2)", cuda_fp8_encode<__NV_SATFINITE, __NV_E5M2>,
                    cuda_fp8_decode<__NV_E5M2>});
  if (same_format(f, with(core::kE5M2, Overflow::kInfOrNan)))
    refs.push_back(
        {"cuda:__nv_cvt_float_to_fp8(NOSAT,E5M2)", cuda_fp8_encode<__NV_NOSAT, __NV_E5M2>, cuda_fp8_decode<__NV_E5M2>});
  if (same_format(f, core::kE2M3Fn))
    refs.push_back({"cuda:__nv_cvt_float_to_fp6(E2M3,cudaRoundNearest)", cuda_fp6_encode<__NV_E2M3, cudaRoundNearest>,
                    cuda_fp6_decode<__NV_E2M3>});
  if (same_format(f, with(core::kE2M3Fn, Rounding::kTowardZero)))
    refs.push_back({"cuda:__nv_cvt_float_to_fp6(E2M3,cudaRoundZero)", cuda_fp6_encode<__NV_E2M3, cudaRoundZero>,
                    cuda_fp6_decode<__NV_E2M3>});
  if (same_format(f, core::kE3M2Fn))
    refs.push_back({"cuda:__nv_cvt_float_to_fp6(E3M2,cudaRoundNearest)", cuda_fp6_encode<__NV_E3M2, cudaRoundNearest>,
                    cuda_fp6_decode<__NV_E3M2>});
  if (same_format(f, with(core::kE3M2Fn, Rounding::kTowardZero)))
    refs.push_back({"cuda:__nv_cvt_float_to_fp6(E3M2,cudaRoundZero)", cuda_fp6_encode<__NV_E3M2, cudaRoundZero>,
                    cuda_fp6_decode<__NV_E3M2>});
  if (same_format(f, core::kE2M1Fn))
    refs.push_back(
        {"cuda:__nv_cvt_float_to_fp4(E2M1,cudaRoundNearest)", cuda_fp4_encode<cudaRoundNearest>, cuda_fp4_decode});
  if (same_format(f, with(core::kE2M1Fn, Rounding::kTowardZero)))
    refs.push_back({"cuda:__nv_cvt_float_to_fp4(E2M1,cudaRoundZero)", cuda_fp4_encode<cudaRoundZero>, cuda_fp4_decode});
  if (same_format(f, core::kFp16)) refs.push_back({"cuda:__float2half_rn", cuda_half_encode, cuda_half_decode});
  if (same_format(f, core::kBf16)) refs.push_back({"cuda:__float2bfloat16_rn", cuda_bf16_encode, cuda_bf16_decode});
#endif
  return refs;
}

}  // namespace vapr::verify
