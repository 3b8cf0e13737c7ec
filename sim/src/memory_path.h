// The cycle-level memory path of one SM around the converter units (SystemC-only):
// warps -> issue slots -> LSU (register port, converter units) -> L2 slice -> DRAM channel,
// for the three placements of sim_config.h. One clocked process advances every component
// once per rising edge in a fixed order (consumers before producers), so an item moves at
// most one stage per cycle and runs are deterministic.
#pragma once

#include <systemc>

#include <cstdint>
#include <vector>

#include "vapr/core/fp_format.h"
#include "vapr/sim/sim_config.h"

namespace vapr::sim::detail {

/// What a run of the path produced beyond the timing.
struct PathOutput {
  std::vector<PhaseResult> phases;
  std::vector<uint32_t> input;   ///< the FP32 tensor (bit patterns)
  std::vector<uint32_t> memory;  ///< the stored tensor after the run (packed words)
  std::vector<uint32_t> loaded;  ///< FP32 values the load phase delivered (kLoad phases)
  uint64_t edges = 0;
};

/// Elaborates the path for `config`, runs it to completion and returns what it measured.
/// Call once per process (SystemC elaborates once).
/// With a `wave` path, the converter slices' signals of the first `wave.cycles` cycles go
/// to that FST file (the caller renames it into place).
PathOutput run_path(const SimConfig& config, const core::FpFormat& format, uint32_t fmt_sel,
                    const WaveRequest& wave = {});

/// The synthetic tensor: `count` FP32 bit patterns from `seed`, a mix of normal values over a
/// wide exponent range, values near every format's subnormal range, zeros, FP32 subnormals,
/// Inf and NaN, so a data check exercises every rounding path.
std::vector<uint32_t> synthetic_tensor(uint64_t count, uint64_t seed);

}  // namespace vapr::sim::detail
