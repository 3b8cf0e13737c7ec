// Configuration and results of the SystemC cycle-level model of converter units in one SM's
// memory path, as plain C++: no SystemC header is included here, so C++20 clients
// (the CLI, gpu_model/) use the model without seeing SystemC.
//
// Each run elaborates a fresh SystemC model in a child process (SystemC allows one
// elaboration per process), so any number of configurations can run from one program.
// Units: cycles are SM clock cycles; bytes are bytes; "values" are FP32 tensor elements.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vapr/core/converter_path.h"
#include "vapr/gpu_model/device_profile.h"

namespace vapr::sim {

/// Where FP32 <-> FPn conversion happens.
enum class Placement {
  kNone,  ///< no conversion: the tensor is stored as FP32 (the baseline)
  kLsu,   ///< converter units in the load/store path: pack on store, unpack on load (proposed)
  kSm,    ///< SM instructions in registers competing for issue slots (today's FP16/FP8 path)
};

/// What the warps do with the tensor.
enum class Direction {
  kLoad,       ///< read the stored tensor into registers as FP32
  kStore,      ///< write FP32 registers into the stored tensor
  kStoreLoad,  ///< store, then load back (the data check: pack -> memory -> unpack)
};

/// A converter configuration: the unit the proposal would add to each SM.
struct ConverterConfig {
  std::string format = "e4m3fn";                           ///< any vapr format name (core/format_name.h)
  int lanes_per_cycle = core::kConverterValuesPerSmCycle;  ///< FP32 values one unit converts per cycle (requested)
  int pipe_regs = 1;                                       ///< pipeline registers (NumPipeRegs) of each slice
  int units_per_sm = 1;                                    ///< units per SM
};

/// The synthetic stream driver: a tensor of `elements` FP32 values walked sequentially,
/// split into contiguous chunks, one per warp. (Trace-driven runs plug in as
/// another driver of the same warp programs.)
struct StreamConfig {
  uint64_t elements = 1u << 18;
  Direction direction = Direction::kLoad;
  int warps = 0;            ///< resident warps of the SM; 0 = the device's maximum
  int loads_in_flight = 4;  ///< independent loads a warp issues before waiting (ILP)
  uint64_t seed = 1;        ///< seed of the synthetic tensor values
};

/// Memory-path parameters of one SM, from a device profile (see from_device()).
struct PathParams {
  double sm_clock_mhz = 0;
  double dram_bytes_per_cycle = 0;  ///< this SM's share of DRAM bandwidth
  double l2_bytes_per_cycle = 0;
  int l2_latency_cycles = 0;
  int dram_latency_cycles = 0;  ///< beyond the L2 latency
  int lsu_lanes = 32;           ///< 32-bit values the LSU moves to/from registers per cycle
  int issue_width = 4;          ///< warp instructions issued per cycle (schedulers)
  int max_warps = 64;
  int lsu_queue_depth = 8;  ///< memory instructions waiting for the LSU (assumption)
  /// 32 B sectors in flight per SM. Assumption: 1024 (32 KB) is above what Little's law
  /// asks of an H100 SM (12.8 B/cycle x ~1200 cycles = 15 KB), so it does not bind.
  int max_outstanding_sectors = 1024;
  bool l2_resident = false;  ///< the tensor is in L2 already (else it streams to/from DRAM)
  /// kSm placement: thread instructions per converted value; < 0: the default for the
  /// format (assumption, see sim_config.cpp).
  double sm_ops_per_value = -1;
};

/// Fills PathParams from a device profile (`measured_bandwidth`: use the measured copy
/// bandwidth when the profile has one).
PathParams from_device(const gpu_model::DeviceProfile& device, bool measured_bandwidth = false);

/// One complete run.
struct SimConfig {
  std::string device = "h100_sxm5_80gb";
  Placement placement = Placement::kLsu;
  ConverterConfig converter;
  StreamConfig stream;
  PathParams path;  ///< from_device(device) unless the caller changed it
};

/// Timing of one converter unit on its own, fed every cycle with its output always ready.
struct UnitTiming {
  int values_per_word = 0;      ///< k = floor(32 / width)
  int slices = 0;               ///< word slices of the unit: max(1, floor(lanes / k))
  int lanes = 0;                ///< values per cycle the unit can take: slices * k
  int latency_cycles = 0;       ///< accept edge to result edge, measured on the first word
  double values_per_cycle = 0;  ///< sustained, measured over the whole run
  uint64_t words = 0;
  uint64_t cycles = 0;        ///< first accept to last result
  uint64_t stall_cycles = 0;  ///< slice-cycles with an operation waiting at a stalled input
};

/// Results of one kernel (one direction) through the memory path.
struct PhaseResult {
  std::string direction;
  uint64_t cycles = 0;          ///< first issue to last byte written / value delivered
  double values_per_cycle = 0;  ///< elements / cycles
  uint64_t dram_bytes = 0;
  uint64_t l2_bytes = 0;
  uint64_t fp32_bytes = 0;   ///< 4 * elements
  double bytes_vs_fp32 = 0;  ///< dram_bytes / fp32_bytes (l2 bytes when resident)
  uint64_t mem_instructions = 0;
  uint64_t cvt_instructions = 0;        ///< kSm: warp instructions spent converting
  uint64_t issue_stall_cycles = 0;      ///< cycles a scheduler had a blocked warp and issued nothing
  uint64_t converter_stall_cycles = 0;  ///< slice-cycles an operation waited (input or output)
  uint64_t converter_busy_cycles = 0;   ///< cycles some slice held or accepted an operation
  int converter_latency_min = -1;       ///< per-word converter latency, cycles (-1: no converter)
  int converter_latency_max = -1;
  double mean_load_latency_cycles = 0;  ///< ld issue to values in registers
};

/// Everything one run measured.
struct SimResult {
  SimConfig config;
  std::string format_name;  ///< canonical name
  int width_bits = 0;
  UnitTiming unit;  ///< converter on its own (kLsu) or zeros
  std::vector<PhaseResult> phases;
  uint64_t values_checked = 0;    ///< kStoreLoad + kLsu: values compared with core::round_trip
  uint64_t mismatches = 0;        ///< of those, bit patterns that differ
  uint64_t simulated_cycles = 0;  ///< every SystemC cycle of the run, reset included
  double wall_seconds = 0;        ///< simulation time (elaboration excluded)
  double cycles_per_second = 0;   ///< simulated cycles per wall second
  double values_per_second = 0;   ///< tensor elements simulated per wall second
};

/// Validates `config` (format name, pipeline registers among the built variants, positive
/// sizes); throws vapr::ConfigError naming the bad setting.
void validate(const SimConfig& config);

/// A waveform of one run: every signal of the Verilated converter slices (sim/rtl/
/// vapr_sim_slice.sv and the rtl/ units inside) for the first `cycles` SM clock cycles, reset
/// included, written as FST to `path` once the run has succeeded (temporary file + rename).
/// Only runs with converter units (Placement::kLsu) have slices to trace.
struct WaveRequest {
  std::string path;  ///< "" = no waveform
  uint64_t cycles = 2000;
};

/// Runs one configuration (in a child process); throws vapr::Error when it fails, and
/// vapr::ConfigError for a bad configuration or waveform request.
SimResult simulate(const SimConfig& config, const WaveRequest& wave = {});

/// Runs one converter unit on its own for `words` words (pack when `unpack` is false).
UnitTiming measure_unit(const ConverterConfig& converter, bool unpack, uint64_t words = 256);

/// Pipeline registers the simulator's slice was built with (sim/CMakeLists.txt).
std::vector<int> available_pipe_regs();

/// The rtl/ unit vapr_cast_pipe as it is (e4m3fn encode), Verilated for SystemC with
/// NumPipeRegs = `num_pipe_regs` (one of available_cast_pipe_regs()): latency of each of
/// `operations` operations fed back to back, in cycles, and its results with their inputs.
struct CastPipeRun {
  std::vector<int> latencies;
  std::vector<uint32_t> inputs, results;
  uint64_t cycles = 0;  ///< first accept to last result
};
CastPipeRun run_cast_pipe(int num_pipe_regs, const std::vector<uint32_t>& inputs, bool output_stalls = false);
std::vector<int> available_cast_pipe_regs();

/// `result` as JSON text (the same fields as SimResult).
std::string result_json(const SimResult& result);

std::string to_string(Placement placement);
std::string to_string(Direction direction);
Placement parse_placement(const std::string& text);
Direction parse_direction(const std::string& text);

}  // namespace vapr::sim
