// A precision configuration: the storage format of each of the five tensors.
//
// File schema `vapr.precision/1` (YAML or JSON, chosen by the file extension):
//
//   schema: vapr.precision/1        # required
//   name: vapr-default              # optional label
//   tensors:                        # required; tensors left out stay FP32
//     out_spheres: fp16:sat
//     grad_out_spheres: e4m3fn
//
// Every format is a name in the grammar of format_name.h: an element format (EkMj, presets) or
// a block-scaled format (mxfp8e4m3, ..., mxfp4, nvfp4; block_format.h), the block taken along
// the tensor's flattened order as it is packed. Unknown keys, unknown tensors,
// non-string formats and bad format names are errors naming the file, the key and its line
// (YAML) or key path (JSON).
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <utility>

#include <cstddef>
#include <optional>

#include "vapr/core/block_format.h"
#include "vapr/core/catalog.h"
#include "vapr/core/fp_format.h"
#include "vapr/core/tensors.h"

namespace vapr::core {

inline constexpr std::string_view kPrecisionSchema = "vapr.precision/1";

struct PrecisionConfig {
  std::string name = "fp32";
  /// Each tensor's element format; for a block-scaled tensor, its block's element format.
  std::array<FpFormat, kTensorCount> formats = {kFp32, kFp32, kFp32, kFp32, kFp32};
  /// The block-scaled format of a tensor stored as one (its elements are formats[t]).
  std::array<std::optional<BlockFormat>, kTensorCount> blocks{};

  const FpFormat& format(Tensor t) const { return formats[static_cast<int>(t)]; }
  FpFormat& format(Tensor t) { return formats[static_cast<int>(t)]; }
  const std::optional<BlockFormat>& block(Tensor t) const { return blocks[static_cast<int>(t)]; }
  bool has_blocks() const {
    for (const auto& b : blocks)
      if (b) return true;
    return false;
  }
  /// Bytes tensor `t` of `count` values occupies in storage: packed elements (pack.h), plus
  /// the scales for a block-scaled tensor (BlockFormat::packed_bytes).
  size_t storage_bytes(Tensor t, size_t count) const;
  /// Bits per value of tensor `t`, a block's scale included (BlockFormat::bits_per_value).
  double bits_per_value(Tensor t) const;
  /// The name a tensor's format is written with (format_name or block_format_name).
  std::string format_name_of(Tensor t) const;
};

/// Every tensor in `format` (the FP16 / FP8 storage paths, fake:<format>).
inline PrecisionConfig uniform_precision(const FpFormat& format, std::string name) {
  static_assert(kTensorCount == 5, "one format per tensor below");
  PrecisionConfig c;
  c.name = std::move(name);
  c.formats = {format, format, format, format, format};  // not array::fill: GCC 12 warns falsely
  return c;
}

enum class ConfigSyntax { kYaml, kJson };

/// Parses configuration text; `source` names it in error messages.
PrecisionConfig parse_precision_config(std::string_view text, ConfigSyntax syntax, std::string_view source);

/// Reads a .yaml/.yml/.json file; throws vapr::ConfigError.
PrecisionConfig load_precision_config(const std::filesystem::path& path);

/// The configuration as JSON text (schema vapr.precision/1), canonical format names.
std::string precision_config_to_json(const PrecisionConfig& config);

}  // namespace vapr::core
