// Converter timing measured by sim/ (schema `vapr.converter-timing/1`, sim/README.md), turned
// into the traffic model's ConverterCost.
//
// The SystemC model measures, per format, one converter unit on its own (pack and unpack
// latency in SM cycles, sustained values per cycle), the units per SM, and the SM instructions
// per value it assumed for the SM placement. Only those numbers enter the model: the stream
// speedups in the same file belong to sim/'s one-SM memory path, not to whole kernels.
//
// The model takes one ConverterCost per prediction, while a configuration may mix formats.
// cost_for() takes the worst case over the configuration's narrowed formats (longest latency,
// lowest throughput, most SM instructions per value): a kernel's converters must handle every
// format it touches, and being pessimistic about the converter never inflates a speedup. In the
// committed H100 table every format has the same latency and throughput within 8 %, so the
// choice moves predictions little. A tensor stored in an OCP MX block format takes the block
// converters' latency and rate (`vapr sim --block`) where they were measured.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vapr/core/block_format.h"
#include "vapr/core/fp_format.h"
#include "vapr/core/precision_config.h"
#include "vapr/gpu_model/traffic_model.h"

namespace vapr::gpu_model {

inline constexpr std::string_view kConverterTimingSchema = "vapr.converter-timing/1";

/// One record of the table: what sim/ measured for one format.
struct ConverterTimingEntry {
  std::string format_name;  ///< as written in the file ("e4m3fn", "E3M2", "E5M10", ...)
  core::FpFormat format;
  int width_bits = 32;
  int units_per_sm = 1;
  double pack_latency_cycles = 0, unpack_latency_cycles = 0;      ///< SM cycles
  double pack_values_per_cycle = 0, unpack_values_per_cycle = 0;  ///< per unit
  int pack_lanes = 0,
      unpack_lanes = 0;         ///< FP32 values the unit's slices convert per cycle, at most (0: not in the table)
  double sm_ops_per_value = 0;  ///< SM placement: instructions per value (max of load, store)
};

/// One block converter pair as sim/ clocked it (`vapr sim --block`, vapr.block-timing/2): a
/// block a cycle per direction (32 values for OCP MX, 16 for NVFP4). An SM gets as many pairs
/// as 32 values a cycle need (one MX pair, two NVFP4 pairs), as the share report prices them.
struct BlockTimingEntry {
  std::string format_name;  ///< e.g. "mxfp4", "nvfp4"
  core::BlockFormat format;
  int pairs_per_sm = 1;                                             ///< 32 / the block size
  double quant_latency_cycles = 0, dequant_latency_cycles = 0;      ///< SM cycles (the worst block)
  double quant_values_per_cycle = 0, dequant_values_per_cycle = 0;  ///< sustained, one pair
};

struct ConverterTiming {
  std::string file;
  std::string device;  ///< the profile sim/ ran with
  std::vector<ConverterTimingEntry> entries;
  /// The block converters, from block_timing.json beside the table when it is there (a sink
  /// that keeps up); a block-format tensor without an entry is priced with its element format.
  std::vector<BlockTimingEntry> blocks;
  std::string blocks_file;  ///< "" when none was read

  /// The block converters' entry for `format`, or null.
  const BlockTimingEntry* block_entry_for(const core::BlockFormat& format) const;

  /// The entry for `format`: same exponent and mantissa bits (a converter's timing depends on
  /// its datapath, not on the overflow or specials choice), else the same storage width.
  /// Throws vapr::ConfigError naming the file and the format when neither exists.
  const ConverterTimingEntry& entry_for(const core::FpFormat& format) const;

  /// Worst case over the configuration's non-FP32 formats (see the file comment); the model's
  /// defaults when every tensor is FP32 (no converter runs then).
  ConverterCost cost_for(const core::PrecisionConfig& config) const;
};

/// The committed H100 table below a folder of reports (`vapr sim --sweep catalog --out reports/sim`):
/// every command's default converter timing.
inline std::filesystem::path committed_converter_timing(const std::filesystem::path& reports_dir) {
  return reports_dir / "sim" / "converter_timing_catalog_h100_sxm5_80gb.json";
}

/// Reads and validates a table, and block_timing.json beside it when that exists; throws
/// vapr::ConfigError naming the file and the JSON pointer of the first missing or bad field.
ConverterTiming load_converter_timing(const std::filesystem::path& file);
/// Reads sim/'s block converter timing (vapr.block-timing/2) into `timing.blocks`; a run that
/// disagreed with vapr::core (mismatches > 0) is an error, not a timing.
void load_block_timing(const std::filesystem::path& file, ConverterTiming& timing);
/// The same from text; `source` names it in errors.
ConverterTiming parse_converter_timing(std::string_view text, std::string_view source);

}  // namespace vapr::gpu_model
