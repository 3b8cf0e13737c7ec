// Block encode/decode for the OCP MX formats and NVFP4 (block_format.h), bit-exact.
//
// OCP MX (OCP Microscaling Formats (MX) v1.0, section 6.3, and its reference code,
// microsoft/microxcaling mx/mx_ops.py _quantize_mx), for a block V_1..V_k, k <= 32:
// * Scale: X = 2^(floor(log2(max_i |V_i|)) - emax_elem), emax_elem being the exponent of the
//   element format's largest normal number (E4M3 8, E5M2 15, E2M3 2, E3M2 4, E2M1 2). The
//   exponent is clamped to E8M0's range [-127, 127]. floor(log2) is taken exactly from the FP32
//   bits (subnormal inputs included). From FP32 input the exponent never exceeds 127 - 2, so
//   only the lower clamp ever acts: a block whose largest magnitude is below 2^(emax_elem-127)
//   gets X = 2^-127 (code 0) and its elements go subnormal or to zero.
// * Elements: P_i = V_i / X rounded to the element format with round-to-nearest-even (IEEE 754
//   4.3.1, vapr's one rounder, round_raw) and saturated to the element's largest finite value
//   ("clamping normal numbers" in section 6.3). V_i / X is formed exactly (X is a power of two:
//   only the exponent moves), so there is one rounding. Because the scale takes the floor of
//   log2(amax), an amax whose mantissa exceeds the element's largest mantissa saturates
//   (e.g. MXFP4: amax = 7 gives X = 1 and P = 6).
// * NaN or +-Inf anywhere in the block: the scale is the E8M0 NaN (0xFF) and every element
//   code is 0. Section 5.3 says a NaN scale makes every value of the block NaN whatever the
//   elements hold; the reference code produces exactly this case for NaN and Inf inputs
//   (its shared exponent becomes NaN). So one Inf turns its whole block into NaNs, even in
//   MXFP8 E5M2, whose elements could hold an Inf.
// * All-zero block (zeros of either sign): X = 2^-127 (code 0), the reference code's choice
//   (it takes log2 of the smallest FP32 normal for amax = 0 and clamps); the elements are
//   signed zeros.
// * Decode: X * P_i. Every value the encoder writes is exact in FP32; a code pair from
//   elsewhere whose product exceeds FP32 (only E8M0 codes above what FP32 input produces) gives
//   +-Inf, by IEEE rounding of the product. A NaN scale decodes every element to NaN; element
//   NaN/Inf codes (FP8) decode to NaN/Inf.
//
// NVFP4 (NVIDIA's format, not OCP v1.0; NVIDIA's blog "Introducing NVFP4 for Efficient and
// Accurate Low-Precision Inference" (2025) and the recipe of "Pretraining Large Language Models
// with NVFP4" (NVIDIA, arXiv:2509.25149)): 16 E2M1 elements share an FP8 E4M3 scale, and the
// tensor has one FP32 scale s_t, chosen so that the tensor's largest magnitude maps onto the
// largest E4M3 scale times the largest E2M1 value: s_t = amax_tensor / (6 * 448) (FP32
// division; amax over the finite values; 1 if that amax is 0; raised to 2^-126 if smaller, so
// that s_t is a normal number). Each block, in FP32 arithmetic with round-to-nearest-even at
// every step, in this order (vapr's reading of the recipe; the order is vapr's choice):
//   s_b = E4M3(fp32(fp32(amax_b / 6) / s_t))        E4M3 round-to-nearest-even, saturating at 448
//   D   = fp32(s_b * s_t)                            the block's decode scale
//   P_i = E2M1(fp32(V_i / D))                         nearest-even, saturating at 6; 0 if D == 0
//   decode: fp32(fp32(P_i * s_b) * s_t)              (the inner product is exact)
// The element step rounds twice (FP32, then E2M1), as an FP32 implementation of the recipe does.
// NaN or +-Inf in a block gives the E4M3 NaN scale code 0x7F, element codes 0, and NaN on
// decode (the MX rule; E2M1 itself has no NaN). A tensor scale that is not a positive finite
// number gives NaN blocks. E4M3 scale codes with the sign bit set are never written; decode
// takes whatever value the code has.
#pragma once

#include <cstddef>
#include <cstdint>

#include "vapr/core/block_format.h"
#include "vapr/core/catalog.h"
#include "vapr/core/convert.h"
#include "vapr/core/e8m0.h"
#include "vapr/core/fp_format.h"
#include "vapr/core/host_device.h"

namespace vapr::core {

/// The E4M3 code of NVFP4's NaN scale (kE4M3Fn's only positive NaN).
inline constexpr uint32_t kNvfp4NanScale = 0x7Fu;
/// 6 * 448: E2M1's largest value times E4M3's; NVFP4's tensor scale maps amax onto it.
inline constexpr float kNvfp4ScaleRange = 2688.0f;

/// floor(log2(|x|)) of a finite non-zero FP32 value, exactly (FP32 subnormals included).
VAPR_HD constexpr int floor_log2_fp32(uint32_t bits) {
  const uint32_t exp_field = (bits >> 23) & 0xFFu;
  if (exp_field != 0) return static_cast<int>(exp_field) - 127;
  return detail::msb_index(bits & 0x7FFFFFu) - 149;
}

/// emax_elem of OCP MX v1.0 section 6.3: the exponent of the format's largest normal number.
VAPR_HD constexpr int largest_normal_exponent(const FpFormat& element) {
  return static_cast<int>(element.max_finite_magnitude() >> element.man_bits) - element.bias();
}

/// The OCP rule for the exponent taken from a block's largest magnitude: floor(log2(amax)).
/// Parameterised (as TiesToEven in convert.h) only so that the tests can show they catch a
/// different rule; production code uses this one.
struct OcpFloorExponent {
  VAPR_HD static constexpr int amax_exponent(uint32_t amax_bits) { return floor_log2_fp32(amax_bits); }
};

/// The E8M0 scale code of a block whose largest magnitude has FP32 bits `amax_bits` (sign
/// clear): NaN for a NaN or Inf amax, 2^-127 for zero, else the OCP rule with the clamp.
template <class ExponentRule = OcpFloorExponent>
VAPR_HD constexpr uint32_t mx_scale_code(uint32_t amax_bits, const FpFormat& element) {
  amax_bits &= 0x7FFFFFFFu;
  if (amax_bits >= 0x7F800000u) return kE8M0Nan;
  if (amax_bits == 0) return e8m0_from_exponent(kE8M0MinExponent);
  return e8m0_from_exponent(ExponentRule::amax_exponent(amax_bits) - largest_normal_exponent(element));
}

/// One element: FP32 bits V -> the element code of V / 2^scale_exp (nearest-even, then the
/// element format's overflow rule; the MX element presets saturate). Zeros keep their sign.
/// NaN and Inf follow the element format's own rules (convert.h); mx_encode_block never passes
/// them, since they make the whole block NaN.
template <class TieRule = TiesToEven>
VAPR_HD constexpr uint32_t mx_encode_element(uint32_t bits, int scale_exp, const FpFormat& element) {
  RawFloat raw = raw_from_fp32(bits);
  if (raw.is_nan || raw.is_inf || raw.is_zero) return fpn_from_special(raw, element);
  raw.exp -= scale_exp;  // V / X exactly: X = 2^scale_exp only moves the exponent
  return fpn_from_rounded(round_raw<TieRule>(raw, element, 0), element);
}

/// FP32 bits times 2^e, rounded to nearest-even FP32 (exact unless the result leaves FP32's
/// range: then +-Inf, or a rounded subnormal). Zeros, Inf and NaN are returned unchanged.
VAPR_HD constexpr uint32_t fp32_times_pow2(uint32_t bits, int e) {
  RawFloat raw = raw_from_fp32(bits);
  if (raw.is_nan || raw.is_inf || raw.is_zero) return bits;
  raw.exp += e;
  const FpFormat fp32{};  // FpFormat's defaults are FP32 (E8M23, IEEE, Inf on overflow)
  return fpn_from_rounded(round_raw(raw, fp32, 0), fp32);
}

/// One element of an MX block -> FP32 bits: X * P, NaN whenever the scale is NaN.
VAPR_HD constexpr uint32_t mx_decode_element(uint32_t code, uint32_t scale_code, const FpFormat& element) {
  if (e8m0_is_nan(scale_code)) return 0x7FC00000u;
  return fp32_times_pow2(fpn_to_fp32(code, element), e8m0_exponent(scale_code));
}

/// Encodes one MX block values[0..n) (n <= 32; a partial block uses the same rule over its n
/// values) into codes[0..n) and returns its E8M0 scale code (file comment: every rule).
template <class TieRule = TiesToEven, class ExponentRule = OcpFloorExponent>
VAPR_HD inline uint32_t mx_encode_block(const float* values, int n, const FpFormat& element, uint32_t* codes) {
  // Magnitudes of non-negative FP32 values order like their bit patterns, so the largest
  // magnitude is found on integers; anything at or above 0x7F800000 is Inf or NaN.
  uint32_t amax = 0;
  bool special = false;
  for (int i = 0; i < n; ++i) {
    const uint32_t magnitude = detail::bits_from_float(values[i]) & 0x7FFFFFFFu;
    if (magnitude >= 0x7F800000u)
      special = true;
    else if (magnitude > amax)
      amax = magnitude;
  }
  if (special) {
    for (int i = 0; i < n; ++i) codes[i] = 0;
    return kE8M0Nan;
  }
  const uint32_t scale = mx_scale_code<ExponentRule>(amax, element);
  const int scale_exp = e8m0_exponent(scale);
  for (int i = 0; i < n; ++i)
    codes[i] = mx_encode_element<TieRule>(detail::bits_from_float(values[i]), scale_exp, element);
  return scale;
}

/// Decodes one MX block: values[i] = X * P_i.
VAPR_HD inline void mx_decode_block(uint32_t scale_code, const uint32_t* codes, int n, const FpFormat& element,
                                    float* values) {
  for (int i = 0; i < n; ++i) values[i] = detail::float_from_bits(mx_decode_element(codes[i], scale_code, element));
}

/// NVFP4's per-tensor FP32 scale for a tensor whose largest finite magnitude is `amax`.
VAPR_HD inline float nvfp4_tensor_scale_from_amax(float amax) {
  if (!(amax > 0.0f)) return 1.0f;  // an all-zero tensor: any scale works; 1 is neutral
  const float s = amax / kNvfp4ScaleRange;
  const float min_normal = detail::float_from_bits(0x00800000u);  // 2^-126
  return s < min_normal ? min_normal : s;
}

/// NVFP4's per-tensor FP32 scale of values[0..count): amax over the finite values / 2688.
VAPR_HD inline float nvfp4_tensor_scale(const float* values, size_t count) {
  uint32_t amax = 0;
  for (size_t i = 0; i < count; ++i) {
    const uint32_t magnitude = detail::bits_from_float(values[i]) & 0x7FFFFFFFu;
    if (magnitude < 0x7F800000u && magnitude > amax) amax = magnitude;
  }
  return nvfp4_tensor_scale_from_amax(detail::float_from_bits(amax));
}

/// Encodes one NVFP4 block values[0..n) (n <= 16) under tensor scale `tensor_scale` into E2M1
/// codes[0..n) and returns its E4M3 scale code (file comment: every rule).
template <class TieRule = TiesToEven>
VAPR_HD inline uint32_t nvfp4_encode_block(const float* values, int n, float tensor_scale, uint32_t* codes) {
  uint32_t amax_bits = 0;
  bool special = !(tensor_scale > 0.0f) || (detail::bits_from_float(tensor_scale) >= 0x7F800000u);
  for (int i = 0; i < n; ++i) {
    const uint32_t magnitude = detail::bits_from_float(values[i]) & 0x7FFFFFFFu;
    if (magnitude >= 0x7F800000u)
      special = true;
    else if (magnitude > amax_bits)
      amax_bits = magnitude;
  }
  if (special) {
    for (int i = 0; i < n; ++i) codes[i] = 0;
    return kNvfp4NanScale;
  }
  const FpFormat scale_format = kE4M3Fn;
  const FpFormat element = kE2M1Fn;
  const float amax = detail::float_from_bits(amax_bits);
  const float ratio = (amax / 6.0f) / tensor_scale;
  const uint32_t scale = fp32_to_fpn<TieRule>(detail::bits_from_float(ratio), scale_format);
  const float decode_scale = decode(scale, scale_format) * tensor_scale;
  for (int i = 0; i < n; ++i) {
    const uint32_t bits = detail::bits_from_float(values[i]);
    if (decode_scale == 0.0f) {  // the block's scale rounded to zero: only zeros remain
      codes[i] = (bits >> 31) != 0 ? element.sign_mask() : 0u;
      continue;
    }
    const float scaled = values[i] / decode_scale;
    codes[i] = fp32_to_fpn<TieRule>(detail::bits_from_float(scaled), element);
  }
  return scale;
}

/// Decodes one NVFP4 block: values[i] = (P_i * s_b) * s_t, NaN when s_b is a NaN code.
VAPR_HD inline void nvfp4_decode_block(uint32_t scale_code, const uint32_t* codes, int n, float tensor_scale,
                                       float* values) {
  const FpFormat scale_format = kE4M3Fn;
  const FpFormat element = kE2M1Fn;
  const float s_b = decode(scale_code, scale_format);  // NaN codes decode to NaN
  for (int i = 0; i < n; ++i) values[i] = (decode(codes[i], element) * s_b) * tensor_scale;
}

/// Encodes one block of either family; `tensor_scale` is used by NVFP4 only.
template <class TieRule = TiesToEven>
VAPR_HD inline uint32_t encode_block(const float* values, int n, const BlockFormat& format, float tensor_scale,
                                     uint32_t* codes) {
  if (format.scale == ScaleType::kE4M3) return nvfp4_encode_block<TieRule>(values, n, tensor_scale, codes);
  return mx_encode_block<TieRule>(values, n, format.element, codes);
}

/// Decodes one block of either family; `tensor_scale` is used by NVFP4 only.
VAPR_HD inline void decode_block(uint32_t scale_code, const uint32_t* codes, int n, const BlockFormat& format,
                                 float tensor_scale, float* values) {
  if (format.scale == ScaleType::kE4M3)
    nvfp4_decode_block(scale_code, codes, n, tensor_scale, values);
  else
    mx_decode_block(scale_code, codes, n, format.element, values);
}

/// Writes codes[0..count) into the dense element bit stream starting at element `first`
/// (element i at bits [i*w, (i+1)*w), little-endian). The bytes touched must start zeroed.
VAPR_HD inline void pack_block_elements(const uint32_t* codes, size_t count, size_t first, const FpFormat& element,
                                        uint8_t* bytes) {
  const size_t w = static_cast<size_t>(element.width());
  for (size_t i = 0; i < count; ++i) {
    const size_t bit = (first + i) * w;
    const uint32_t shifted = (codes[i] & element.code_mask()) << (bit % 8);  // w <= 8: <= 15 bits
    bytes[bit / 8] = static_cast<uint8_t>(bytes[bit / 8] | (shifted & 0xFFu));
    if (shifted >> 8) bytes[bit / 8 + 1] = static_cast<uint8_t>(bytes[bit / 8 + 1] | (shifted >> 8));
  }
}

/// Reads codes[0..count) of the element bit stream starting at element `first`.
VAPR_HD inline void unpack_block_elements(const uint8_t* bytes, size_t count, size_t first, const FpFormat& element,
                                          uint32_t* codes) {
  const size_t w = static_cast<size_t>(element.width());
  for (size_t i = 0; i < count; ++i) {
    const size_t bit = (first + i) * w;
    uint32_t window = bytes[bit / 8];
    if (bit % 8 + w > 8) window |= static_cast<uint32_t>(bytes[bit / 8 + 1]) << 8;
    codes[i] = (window >> (bit % 8)) & element.code_mask();
  }
}

/// Encodes and packs values[0..count) in flattened order: element bytes (format.element_bytes
/// (count) of them, zero-filled here first) and one scale byte per block. For NVFP4 the caller
/// stores `tensor_scale` beside them (nvfp4_tensor_scale gives the rule's choice).
template <class TieRule = TiesToEven>
VAPR_HD inline void encode_blocks(const float* values, size_t count, const BlockFormat& format, float tensor_scale,
                                  uint8_t* elements, uint8_t* scales) {
  for (size_t i = 0, n = format.element_bytes(count); i < n; ++i) elements[i] = 0;
  const size_t b = static_cast<size_t>(format.block_size);
  uint32_t codes[kMaxBlockSize];
  for (size_t start = 0, block = 0; start < count; start += b, ++block) {
    const int n = static_cast<int>(count - start < b ? count - start : b);
    scales[block] = static_cast<uint8_t>(encode_block<TieRule>(values + start, n, format, tensor_scale, codes));
    pack_block_elements(codes, static_cast<size_t>(n), start, format.element, elements);
  }
}

/// Unpacks and decodes values[0..count) written by encode_blocks.
VAPR_HD inline void decode_blocks(const uint8_t* elements, const uint8_t* scales, size_t count,
                                  const BlockFormat& format, float tensor_scale, float* values) {
  const size_t b = static_cast<size_t>(format.block_size);
  uint32_t codes[kMaxBlockSize];
  for (size_t start = 0, block = 0; start < count; start += b, ++block) {
    const int n = static_cast<int>(count - start < b ? count - start : b);
    unpack_block_elements(elements, static_cast<size_t>(n), start, format.element, codes);
    decode_block(scales[block], codes, n, format, tensor_scale, values + start);
  }
}

}  // namespace vapr::core
