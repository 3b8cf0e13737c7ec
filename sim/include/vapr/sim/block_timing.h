// The block converters in the SystemC model: rtl/vapr_block_quant and vapr_block_dequant (as
// Verilated for rtl/harness, one unit per MX element format with the pipeline registers of
// rtl/verif/vapr_verif_block_top.sv, blocks of 32) and vapr_nvfp4_quant / vapr_nvfp4_dequant
// (rtl/verif/vapr_verif_nvfp4_top.sv, blocks of 16, under the tensor scale core derives from the
// whole stream) clocked by SystemC, fed one block a cycle from the simulator's synthetic tensor,
// their valid/ready handshakes
// honoured, the sink ready every cycle or every other cycle. Each direction's latency (accept
// edge to result edge, every block), sustained values per cycle and cycles are what the run
// counted; every block's codes, scale and decoded values are compared with vapr::core.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vapr::sim {

inline constexpr const char* kBlockTimingSchema = "vapr.block-timing/2";

/// One direction of one block unit, as measured.
struct BlockDirectionTiming {
  int pipe_regs = 0;  ///< the unit's NumPipeRegs (vapr_verif_block_top)
  int latency_min = 0, latency_max = 0;
  double values_per_cycle = 0;  ///< blocks x block size over (cycles - latency_max)
  uint64_t cycles = 0;          ///< first accept edge to last result edge
  uint64_t stall_cycles = 0;    ///< cycles a block waited at the unit's input (in_valid, !in_ready)
};

struct BlockUnitTiming {
  std::string format;  ///< e.g. "mxfp4", "nvfp4"
  int block_size = 0;  ///< 32 (OCP MX) or 16 (NVFP4)
  uint64_t blocks = 0;
  bool sink_stalls = false;  ///< the sink took a result every other cycle only
  BlockDirectionTiming quant, dequant;
  uint64_t values_checked = 0;  ///< codes, scales and decoded values compared with vapr::core
  uint64_t mismatches = 0;
};

/// The block formats that have a unit in the model: the MX ones in vapr_verif_block_top's order,
/// then nvfp4.
std::vector<std::string> block_unit_formats();

/// Streams `blocks` (1..2^20) blocks through `format`'s quantiser, then its codes and scales
/// through the dequantiser, in a child process; throws vapr::ConfigError for a format without
/// a unit or a bad count.
BlockUnitTiming measure_block_unit(const std::string& format, uint64_t blocks, bool sink_stalls);

/// The runs as vapr.block-timing/2 JSON and as Markdown (machine, revision, command).
std::string block_timing_json(const std::vector<BlockUnitTiming>& runs, const std::string& command);
std::string block_timing_markdown(const std::vector<BlockUnitTiming>& runs, const std::string& command);

}  // namespace vapr::sim
