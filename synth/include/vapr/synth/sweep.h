// The full area/latency sweep and the figures derived from it: which units,
// formats and libraries are synthesised, the pipeline depth each target clock needs, the
// configurable unit beside the fixed ones, and the cost at GPU scale.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vapr/core/fp_format.h"
#include "vapr/synth/cell_library.h"
#include "vapr/synth/equivalence.h"
#include "vapr/synth/flow.h"
#include "vapr/synth/unit.h"

namespace vapr::synth {

struct ClockTarget {
  const char* device;
  double ghz;
  double period_ps() const { return 1000.0 / ghz; }
};
/// Target clocks: Jetson AGX Orin GPU max, RTX 2080 Ti boost, H100 SXM boost.
inline constexpr std::array<ClockTarget, 3> kClockTargets = {
    {{"Jetson AGX Orin", 1.3}, {"RTX 2080 Ti", 1.545}, {"H100", 1.98}}};

/// Published dies the GPU-scale table compares with.
struct GpuDie {
  const char* chip;
  const char* node;
  double node_nm;  ///< for the stated scaling rule only (4N counted as 5 nm)
  double die_mm2;
  int sms;  ///< SMs on the full die
};
inline constexpr std::array<GpuDie, 2> kGpuDies = {
    {{"TU102 (RTX 2080 Ti)", "TSMC 12 nm FFN", 12, 754, 72}, {"GH100 (H100)", "TSMC 4N", 5, 814, 144}}};

/// The representative formats: the OCP FP4/FP6/FP8 elements, E5M4 and the FP16/BF16 splits.
inline constexpr std::array<const char*, 7> kRepresentative = {"E2M1", "E3M2", "E4M3", "E5M2", "E5M4", "E5M10", "E8M7"};

struct SweepOptions {
  LibrarySettings libraries = default_library_settings();
  FlowSettings flow = default_flow_settings();
  std::filesystem::path rtl_dir = default_rtl_dir();
  std::vector<std::string> only_libraries;           ///< empty: every available library
  int max_pipe_regs = 6;                             ///< deepest pipeline the depth search tries
  std::function<void(const std::string&)> progress;  ///< one line per run
};

/// One synthesised configuration.
struct Measurement {
  std::string library;
  UnitKind unit;
  std::string format;   ///< format_name of the format; for kMulti, the list of formats
  std::string aliases;  ///< other names with the same hardware ("e4m3fn")
  int width = 0;        ///< code bits (0 for kMulti)
  int pipe_regs = 0;
  bool retimed = false;  ///< kPipe: PipeConfig RETIMED, registers moved by ABC's retiming
  double target_ps = 0;
  SynthResult result;
};

/// Flip-flop overhead of one library, from the register-to-register calibration module.
struct Calibration {
  std::string library;
  double clk_to_q_ps = 0;
  double setup_ps = 0;
  double overhead_ps() const { return clk_to_q_ps + setup_ps; }
};

/// Pipeline depth for one target clock, two ways.
/// The rule (an estimate from the unpipelined figure, kept to show where it is wrong):
///   logic   = STA period of the unit with NumPipeRegs = 0, ports launched/captured by flops,
///             minus the library's flop overhead;
///   stages  = ceil(logic / (period - overhead)); registers = stages - 1
///             (0: the conversion fits in one cycle between the surrounding pipeline's flops).
/// The measurement (kPipe): vapr_cast_pipe with PipeConfig RETIMED and NumPipeRegs = 1, 2, ...
/// synthesised at -D = period with ABC retiming its registers into the datapath, until
/// OpenSTA's shortest period for the netlist (ports launched and captured by flops, so every
/// path is register to register) is at most the target period.
struct DepthResult {
  std::string library;
  UnitKind unit;
  std::string format;
  ClockTarget target;
  double logic_ps = 0;               ///< measured datapath delay at this -D
  std::optional<int> regs;           ///< the rule; nullopt: overhead alone leaves no time for logic
  std::optional<int> measured_regs;  ///< fewest retimed registers that meet the period, if any did
  /// The retimed netlist at measured_regs, or the deepest one tried when none met (kPipe only;
  /// the unpipelined run when it meets the period by itself).
  std::optional<Measurement> at;
  int deepest_tried = 0;  ///< registers of the last retimed run
  /// `at`'s bounded equivalence check against the RTL (retimed netlists that met the period).
  std::optional<EquivalenceResult> equivalence;
};

struct SweepResult {
  std::string yosys_version, sta_version, git_revision, timestamp, command;
  std::vector<CellLibrary> libraries;
  std::vector<Calibration> calibrations;
  std::vector<Measurement> measurements;  ///< unpipelined runs at kMapTargetPs
  std::vector<DepthResult> depths;
  std::vector<std::string> notes;  ///< what could not be run, and why
  double map_target_ps = 0;
  int runs = 0, cached_runs = 0;
  int max_pipe_regs = 0;  ///< the options' deepest retimed pipeline
};

/// ABC's -D for unpipelined runs: the fastest target clock's period (H100, 1.98 GHz).
double map_target_ps();

/// Distinct formats to synthesise encode/decode for: catalog plus presets, merged where the
/// hardware is the same (decode ignores overflow and rounding). Each entry: format, aliases.
std::vector<std::pair<core::FpFormat, std::string>> sweep_formats(UnitKind kind);

/// The libraries the options select (only_libraries, else every available one), unpacked into
/// the work folder; throws vapr::ConfigError when none is found.
std::vector<CellLibrary> selected_libraries(const SweepOptions& options);

/// Runs the whole sweep (cached runs are reused). Throws vapr::Error on a tool failure.
SweepResult run_sweep(const SweepOptions& options);

/// Flip-flop overhead of `library`, measured with the calibration module.
Calibration calibrate(const CellLibrary& library, const FlowSettings& flow);

}  // namespace vapr::synth
