// BlockFormat: a block-scaled format, a block of narrow elements sharing one scale.
//
// The six formats vapr knows (names as parse_block_format reads them, format_name.h):
//
//   name        element  block  scale   bits/value  source
//   mxfp8e4m3   E4M3      32    E8M0    8.25        OCP Microscaling Formats (MX) v1.0
//   mxfp8e5m2   E5M2      32    E8M0    8.25        OCP MX v1.0
//   mxfp6e2m3   E2M3      32    E8M0    6.25        OCP MX v1.0
//   mxfp6e3m2   E3M2      32    E8M0    6.25        OCP MX v1.0
//   mxfp4       E2M1      32    E8M0    4.25        OCP MX v1.0 (also spelt mxfp4e2m1)
//   nvfp4       E2M1      16    E4M3    4.5         NVIDIA (not OCP), plus one FP32 scale per tensor
//
// OCP fixes the block at 32 elements. The elements are the OCP element encodings, i.e. the
// presets of catalog.h (E4M3 with one NaN and no Inf, E5M2 IEEE-like, the FP6/FP4 types all
// finite), with round-to-nearest-even and saturation (block_convert.h gives the rules).
//
// Storage ("packing", used by the traffic model): a tensor of n values in flattened order is
// ceil(n / block) blocks, the last one partial when block does not divide n. The elements are
// one dense little-endian bit stream, element i at bits [i*w, (i+1)*w) of the element bytes
// (w = element width; a full block fills whole bytes: 16, 24, 32 and 8 bytes for FP4, FP6, FP8
// and NVFP4's 16 x FP4), so the last byte of a partial block is zero-padded. The scales are a
// separate array of one byte per block (the specification leaves the layout open; this is
// the usual one). NVFP4 adds its 4-byte FP32 tensor scale once per tensor.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "vapr/core/catalog.h"
#include "vapr/core/fp_format.h"
#include "vapr/core/host_device.h"

namespace vapr::core {

/// The type of a block's shared scale.
enum class ScaleType : uint8_t {
  kE8M0,  ///< OCP MX: an unsigned power of two (e8m0.h)
  kE4M3,  ///< NVFP4: an FP8 E4M3 value (kE4M3Fn), always non-negative when vapr writes it
};

struct BlockFormat {
  FpFormat element = kE2M1Fn;
  int16_t block_size = 32;
  ScaleType scale = ScaleType::kE8M0;

  /// NVFP4's per-tensor FP32 scale; the MX formats have none.
  VAPR_HD constexpr bool has_tensor_scale() const { return scale == ScaleType::kE4M3; }
  VAPR_HD constexpr int scale_bits() const { return 8; }
  /// True storage per value, the shared scale included (the tensor scale, 4 bytes per tensor,
  /// is left out): element width + 8 / block size.
  VAPR_HD constexpr double bits_per_value() const {
    return element.width() + static_cast<double>(scale_bits()) / block_size;
  }
  /// Blocks (and so scale bytes) of a tensor of `count` values; the last may be partial.
  VAPR_HD constexpr size_t block_count(size_t count) const {
    const size_t b = static_cast<size_t>(block_size);
    return (count + b - 1) / b;
  }
  /// Bytes of the element bit stream: ceil(count * width / 8).
  VAPR_HD constexpr size_t element_bytes(size_t count) const {
    return (count * static_cast<size_t>(element.width()) + 7) / 8;
  }
  /// Bytes a tensor of `count` values occupies: elements + one scale byte per block, plus the
  /// 4-byte FP32 tensor scale of NVFP4 (an empty tensor occupies nothing).
  VAPR_HD constexpr size_t packed_bytes(size_t count) const {
    if (count == 0) return 0;
    return element_bytes(count) + block_count(count) + (has_tensor_scale() ? 4u : 0u);
  }

  VAPR_HD constexpr bool operator==(const BlockFormat&) const = default;
};

inline constexpr BlockFormat kMxfp8E4M3 = {kE4M3Fn, 32, ScaleType::kE8M0};
inline constexpr BlockFormat kMxfp8E5M2 = {kE5M2, 32, ScaleType::kE8M0};
inline constexpr BlockFormat kMxfp6E2M3 = {kE2M3Fn, 32, ScaleType::kE8M0};
inline constexpr BlockFormat kMxfp6E3M2 = {kE3M2Fn, 32, ScaleType::kE8M0};
inline constexpr BlockFormat kMxfp4 = {kE2M1Fn, 32, ScaleType::kE8M0};
inline constexpr BlockFormat kNvfp4 = {kE2M1Fn, 16, ScaleType::kE4M3};

/// The largest block of any format here (callers may size block buffers with it).
inline constexpr int kMaxBlockSize = 32;

struct NamedBlockFormat {
  std::string_view name;
  BlockFormat format;
};

/// Every block format with its canonical name (parse_block_format also reads `mxfp4e2m1`).
inline constexpr std::array<NamedBlockFormat, 6> kBlockFormats = {{
    {"mxfp8e4m3", kMxfp8E4M3},
    {"mxfp8e5m2", kMxfp8E5M2},
    {"mxfp6e2m3", kMxfp6E2M3},
    {"mxfp6e3m2", kMxfp6E3M2},
    {"mxfp4", kMxfp4},
    {"nvfp4", kNvfp4},
}};

}  // namespace vapr::core
