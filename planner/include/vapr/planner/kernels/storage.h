// How the five tensors are stored, and the one place that reads and writes them.
//
// Every tensor is a sequence of rows of four values (xyz + radius, or xyz gradient + cost),
// [B, H, S, 4] in memory order. A PrecisionPlan gives each tensor, per batch slice (a group
// of seeds), a TensorCodec:
//   - Storage::kFp32 with a format: fake quantisation. The producer writes
//     core::round_trip(value, format) as FP32 (any catalog format or preset; identity for
//     fp32), so the numbers are exactly those the format can hold but the bytes are FP32.
//   - Storage::kFp16: real half storage, packed half2 (__floats2half2_rn / __half22float2),
//     8 bytes a row. Its fake-quant twin is the `fp16` preset (overflow to Inf).
//   - Storage::kFp8E4M3 / kFp8E5M2: real FP8 storage, packed with the hardware conversion
//     (__nv_cvt_float2_to_fp8x2, __NV_SATFINITE) and read back through half2; 4 bytes a row.
//     Fake-quant twins: `e4m3fn`, `e5m2` (both saturate).
//   - Storage::kFp32 with block_size 32: OCP MX block fake quantisation (mxfp8e4m3 ... mxfp4,
//     an E8M0 scale per 32 values). A block's scale depends on all its values, so the producer
//     stores FP32 unrounded and a block pass after it (block_round_trip, one call per block)
//     replaces every block by core::mx_encode_block / mx_decode_block of it. Blocks run along
//     the tensor's flattened [B, H, S, 4] order from the first value of each batch slice; a
//     slice's last block may be short (the MX rule over its values). Readers between the
//     producer and its block pass do not exist: each producer is a kernel of its own.
//   - Storage::kFp32 with block_size 16 and tensor_scale: NVFP4 the same way, its FP32 tensor
//     scale (core::nvfp4_tensor_scale) taken over the batch slice's values of the tensor, the
//     tensor one configuration stores, before the slice's blocks are rounded.
// On the host the native paths use the format library's encode/decode for the same formats,
// which is bit-exact with CUDA's conversions for every non-NaN input (DESIGN.md), so a buffer
// written by one backend reads the same on the other. Lane order: value 0 of a row in the
// least significant bits of the first word, as half2.x and fp8x2's low byte.
#pragma once

#include <cstdint>

#include "vapr/planner/kernels/rng.h"
#include "vapr/core/block_convert.h"
#include "vapr/core/catalog.h"
#include "vapr/core/convert.h"
#include "vapr/core/tensors.h"

#if defined(__CUDACC__)
#include <cuda_fp16.h>
#include <cuda_fp8.h>
#endif

namespace vapr::planner {

enum class Storage : uint8_t { kFp32 = 0, kFp16, kFp8E4M3, kFp8E5M2 };

/// Bytes of one row (four values) stored as `storage`.
VAPR_HD constexpr int row_bytes(Storage storage) {
  switch (storage) {
    case Storage::kFp32: return 16;
    case Storage::kFp16: return 8;
    case Storage::kFp8E4M3:
    case Storage::kFp8E5M2: return 4;
  }
  return 16;
}

/// The format whose fake quantisation equals a native storage kind bit for bit.
VAPR_HD constexpr core::FpFormat native_format(Storage storage) {
  switch (storage) {
    case Storage::kFp32: return core::kFp32;
    case Storage::kFp16: return core::kFp16;
    case Storage::kFp8E4M3: return core::kE4M3Fn;
    case Storage::kFp8E5M2: return core::kE5M2;
  }
  return core::kFp32;
}

struct TensorCodec {
  Storage storage = Storage::kFp32;
  core::FpFormat format = core::kFp32;  ///< fake-quant format (kFp32) or native_format(storage)
  /// 0: value by value; 32: OCP MX blocks of `format` elements with an E8M0 scale; 16 with
  /// tensor_scale: NVFP4 (kFp32 storage only)
  uint8_t block_size = 0;
  bool tensor_scale = false;
};

struct alignas(16) Row4 {
  float x = 0.f, y = 0.f, z = 0.f, w = 0.f;
};

inline constexpr int kMaxSlices = 16;
inline constexpr int kTensors = static_cast<int>(core::kTensorCount);

/// Per-slice codecs and byte layout of the five tensors for one batch shape. Built on the host
/// by make_precision_plan(); kernels take it by value.
struct PrecisionPlan {
  int slice_count = 1;
  int batch_per_slice = 1;                     ///< batch indices b per slice (last one may be short)
  uint64_t seed = 0;                           ///< key of the stochastic-rounding stream
  int rows_per_batch[kTensors] = {};           ///< rows per batch index (H * S)
  uint64_t bytes[kTensors] = {};               ///< total bytes of each tensor
  uint64_t offset[kMaxSlices][kTensors] = {};  ///< byte offset of each slice's first row
  TensorCodec codec[kMaxSlices][kTensors] = {};

  VAPR_HD int slice_of(int b) const {
    const int k = b / batch_per_slice;
    return k < slice_count ? k : slice_count - 1;
  }
};

/// The value a fake-quant store writes: round_trip through the codec's format.
VAPR_HD VAPR_FORCEINLINE float fake_quantize(float value, const core::FpFormat& format, uint32_t random_bits) {
  if (format.is_fp32()) return value;
  return core::round_trip(value, format, random_bits);
}

namespace detail {

VAPR_HD VAPR_FORCEINLINE uint32_t pack_fp16x2(float a, float b) {
#if defined(__CUDA_ARCH__)
  const __half2_raw raw = __floats2half2_rn(a, b);
  return uint32_t{raw.x} | (uint32_t{raw.y} << 16);
#else
  return core::encode(a, core::kFp16) | (core::encode(b, core::kFp16) << 16);
#endif
}

VAPR_HD VAPR_FORCEINLINE void unpack_fp16x2(uint32_t word, float* a, float* b) {
#if defined(__CUDA_ARCH__)
  __half2_raw raw;
  raw.x = static_cast<unsigned short>(word & 0xFFFFu);
  raw.y = static_cast<unsigned short>(word >> 16);
  const float2 f = __half22float2(__half2(raw));
  *a = f.x;
  *b = f.y;
#else
  *a = core::decode(word & 0xFFFFu, core::kFp16);
  *b = core::decode(word >> 16, core::kFp16);
#endif
}

VAPR_HD VAPR_FORCEINLINE uint32_t pack_fp8x2(float a, float b, Storage storage) {
#if defined(__CUDA_ARCH__)
  const __nv_fp8_interpretation_t kind = storage == Storage::kFp8E4M3 ? __NV_E4M3 : __NV_E5M2;
  return __nv_cvt_float2_to_fp8x2(make_float2(a, b), __NV_SATFINITE, kind);
#else
  const core::FpFormat f = native_format(storage);
  return core::encode(a, f) | (core::encode(b, f) << 8);
#endif
}

VAPR_HD VAPR_FORCEINLINE void unpack_fp8x2(uint32_t pair, Storage storage, float* a, float* b) {
#if defined(__CUDA_ARCH__)
  const __nv_fp8_interpretation_t kind = storage == Storage::kFp8E4M3 ? __NV_E4M3 : __NV_E5M2;
  const __half2_raw raw = __nv_cvt_fp8x2_to_halfraw2(static_cast<__nv_fp8x2_storage_t>(pair), kind);
  const float2 f = __half22float2(__half2(raw));
  *a = f.x;
  *b = f.y;
#else
  const core::FpFormat f = native_format(storage);
  *a = core::decode(pair & 0xFFu, f);
  *b = core::decode((pair >> 8) & 0xFFu, f);
#endif
}

}  // namespace detail

/// Address of row `row` of batch index `b` of tensor `t`, and its codec.
VAPR_HD VAPR_FORCEINLINE char* row_address(const PrecisionPlan& plan, core::Tensor t, void* base, int b, int row,
                                           TensorCodec* codec) {
  const int ti = static_cast<int>(t);
  const int k = plan.slice_of(b);
  *codec = plan.codec[k][ti];
  const uint64_t local = static_cast<uint64_t>(b - k * plan.batch_per_slice) * plan.rows_per_batch[ti] + row;
  return static_cast<char*>(base) + plan.offset[k][ti] + local * row_bytes(codec->storage);
}

/// Writes one row through the tensor's codec. `step` counts invocations (stochastic rounding).
VAPR_HD inline void store_row(const PrecisionPlan& plan, core::Tensor t, void* base, int b, int row, Row4 v,
                              uint32_t step) {
  TensorCodec codec;
  char* p = row_address(plan, t, base, b, row, &codec);
  switch (codec.storage) {
    case Storage::kFp32: {
      if (!codec.format.is_fp32() && codec.block_size == 0) {  // blocks: rounded by the block pass
        uint32_t r[4] = {0u, 0u, 0u, 0u};
        if (codec.format.rounding == core::Rounding::kStochastic) {
          const uint32_t index =
              static_cast<uint32_t>((static_cast<uint64_t>(b) * plan.rows_per_batch[static_cast<int>(t)] + row) * 4u);
          for (int lane = 0; lane < 4; ++lane)
            r[lane] = random_word(plan.seed + static_cast<uint64_t>(t), RandomStream::kStochasticRounding, index + lane,
                                  step);
        }
        v.x = fake_quantize(v.x, codec.format, r[0]);
        v.y = fake_quantize(v.y, codec.format, r[1]);
        v.z = fake_quantize(v.z, codec.format, r[2]);
        v.w = fake_quantize(v.w, codec.format, r[3]);
      }
      *reinterpret_cast<Row4*>(p) = v;
      return;
    }
    case Storage::kFp16: {
      uint32_t* w = reinterpret_cast<uint32_t*>(p);
      const uint32_t w0 = detail::pack_fp16x2(v.x, v.y), w1 = detail::pack_fp16x2(v.z, v.w);
#if defined(__CUDA_ARCH__)
      *reinterpret_cast<uint2*>(w) = make_uint2(w0, w1);
#else
      w[0] = w0;
      w[1] = w1;
#endif
      return;
    }
    case Storage::kFp8E4M3:
    case Storage::kFp8E5M2:
      *reinterpret_cast<uint32_t*>(p) =
          detail::pack_fp8x2(v.x, v.y, codec.storage) | (detail::pack_fp8x2(v.z, v.w, codec.storage) << 16);
      return;
  }
}

/// Reads one row back as FP32.
VAPR_HD inline Row4 load_row(const PrecisionPlan& plan, core::Tensor t, const void* base, int b, int row) {
  TensorCodec codec;
  const char* p = row_address(plan, t, const_cast<void*>(base), b, row, &codec);
  Row4 v;
  switch (codec.storage) {
    case Storage::kFp32: return *reinterpret_cast<const Row4*>(p);
    case Storage::kFp16: {
#if defined(__CUDA_ARCH__)
      const uint2 w = *reinterpret_cast<const uint2*>(p);
      detail::unpack_fp16x2(w.x, &v.x, &v.y);
      detail::unpack_fp16x2(w.y, &v.z, &v.w);
#else
      const uint32_t* w = reinterpret_cast<const uint32_t*>(p);
      detail::unpack_fp16x2(w[0], &v.x, &v.y);
      detail::unpack_fp16x2(w[1], &v.z, &v.w);
#endif
      return v;
    }
    case Storage::kFp8E4M3:
    case Storage::kFp8E5M2: {
      const uint32_t w = *reinterpret_cast<const uint32_t*>(p);
      detail::unpack_fp8x2(w & 0xFFFFu, codec.storage, &v.x, &v.y);
      detail::unpack_fp8x2(w >> 16, codec.storage, &v.z, &v.w);
      return v;
    }
  }
  return v;
}

/// Values of tensor `t` in batch slice `k` when the kernels ran over `batch` indices (the
/// last slice takes every index from its first on, as slice_of does).
VAPR_HD inline uint64_t slice_values(const PrecisionPlan& plan, core::Tensor t, int batch, int k) {
  const int first = k * plan.batch_per_slice;
  int last = k + 1 == plan.slice_count ? batch : first + plan.batch_per_slice;
  if (last > batch) last = batch;
  return last > first ? static_cast<uint64_t>(last - first) * plan.rows_per_batch[static_cast<int>(t)] * 4u : 0u;
}

/// Blocks of tensor `t` in batch slice `k` (0 for a value-by-value codec).
VAPR_HD inline uint64_t slice_block_count(const PrecisionPlan& plan, core::Tensor t, int batch, int k) {
  const int size = plan.codec[k][static_cast<int>(t)].block_size;
  return size == 0 ? 0u : (slice_values(plan, t, batch, k) + size - 1) / size;
}

/// The first value of slice `k` of tensor `t` (FP32 storage).
VAPR_HD inline float* slice_data(const PrecisionPlan& plan, core::Tensor t, void* base, int k) {
  return reinterpret_cast<float*>(static_cast<char*>(base) + plan.offset[k][static_cast<int>(t)]);
}

/// The block pass for block `block` of slice `k` of tensor `t` (storage.h's file comment);
/// `tensor_scale` is NVFP4's, ignored by the MX formats.
VAPR_HD inline void block_round_trip(const PrecisionPlan& plan, core::Tensor t, void* base, int batch, int k,
                                     uint64_t block, float tensor_scale) {
  const TensorCodec& codec = plan.codec[k][static_cast<int>(t)];
  const uint64_t start = block * codec.block_size, values = slice_values(plan, t, batch, k);
  const int n = static_cast<int>(values - start < codec.block_size ? values - start : codec.block_size);
  float* v = slice_data(plan, t, base, k) + start;
  const core::BlockFormat format{codec.format, codec.block_size,
                                 codec.tensor_scale ? core::ScaleType::kE4M3 : core::ScaleType::kE8M0};
  uint32_t codes[core::kMaxBlockSize];
  const uint32_t scale = core::encode_block(v, n, format, tensor_scale, codes);
  core::decode_block(scale, codes, n, format, tensor_scale, v);
}

}  // namespace vapr::planner
