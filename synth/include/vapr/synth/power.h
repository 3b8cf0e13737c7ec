// Power and energy of a mapped converter netlist: OpenSTA's `report_power` with switching
// activity measured on a stimulus, not a default.
//
// Debian's OpenSTA (2.0.17, a 2019 build) reads no SAIF or VCD, so the activity enters at the
// input ports and OpenSTA propagates it through the netlist: for every input bit, the share of
// cycles in which it toggles (`set_power_activity -activity`, transitions per clock period) and
// the share of cycles it is 1 (`-duty`), counted on the stimulus fed one value a cycle. The
// propagation is probabilistic (no glitches, no correlation between nets), which the report
// states. A combinational unit converting one value a cycle then burns
//   E = P_total / f  per value,
// so the energy per value depends on the clock only through leakage (dynamic power scales with f).
//
// Stimuli: FP32 bit patterns (uniform random words, or real tensor values dumped by the
// planner's CPU backend, synth/stimulus/). An encoder sees them as they are; a decoder sees
// their codes in the unit's format (core::encode), which is what a decoder reads back.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "vapr/core/fp_format.h"
#include "vapr/synth/flow.h"
#include "vapr/synth/sweep.h"
#include "vapr/synth/unit.h"

namespace vapr::synth {

/// One input bit's switching on a stimulus, one value a cycle.
struct BitActivity {
  double activity = 0;  ///< toggles per cycle, 0..1
  double duty = 0;      ///< share of cycles at 1
};

/// Activity of the low `bits` bits of each word, counted over consecutive words. Throws
/// vapr::ConfigError for fewer than two words or bits outside 1..32.
std::vector<BitActivity> bit_activity(const std::vector<uint32_t>& words, int bits);

/// Words a decoder of `format` reads for FP32 values `words`: their codes (round to nearest
/// even, the format's own overflow and specials).
std::vector<uint32_t> codes_of(const std::vector<uint32_t>& words, const core::FpFormat& format);

/// Activity on one input port: a bus (bits port_<k>_ in the netlist) or a single bit.
struct PortActivity {
  std::string port;
  std::vector<BitActivity> activity;
  bool bus = true;
};

/// What a unit's input ports see of a stimulus: an encoder's FP32 bus (fp32_i) carries the
/// words as they are, a decoder's code bus (code_i) their codes (codes_of). The block units take
/// kSynthBlockSize consecutive words a cycle (the tail that fills no block is dropped): the
/// quantiser's values_i the words themselves, the dequantiser's codes_i and scale_i their OCP MX
/// encoding (core::mx_encode_block, the unit's element format); both hold in_valid_i,
/// out_ready_i and rst_ni at 1 and flush_i at 0, a stream the unit never stalls on.
struct UnitInput {
  std::vector<PortActivity> ports;
  int values_per_cycle = 1;
  /// Mean toggles per cycle over the data bits (the handshake bits left out).
  double mean_data_activity() const;
};
/// Throws vapr::ConfigError for a unit without a stimulus mapping (pack, unpack, pipe, multi).
UnitInput unit_input(UnitKind kind, const core::FpFormat& format, const std::vector<uint32_t>& words);

/// Activity of a bus of `lanes` x `bits` bits that takes `lanes` consecutive words a cycle
/// (bit lane * bits + b is bit b of the lane's word); throws vapr::ConfigError for fewer than
/// two cycles of words.
std::vector<BitActivity> lane_activity(const std::vector<uint32_t>& words, int lanes, int bits);

/// FP32 bit patterns of a little-endian .f32 file (a tensor dump's inputs.f32). Throws
/// vapr::ConfigError naming the file when it is missing, empty or not a whole number of words.
std::vector<uint32_t> read_stimulus(const std::filesystem::path& file);

/// `count` uniform random words from a fixed seed (the same words every run).
std::vector<uint32_t> random_stimulus(size_t count, uint64_t seed = 0x5EEDF00Dull);

/// OpenSTA's report_power totals, in watts.
struct PowerResult {
  double internal_w = 0, switching_w = 0, leakage_w = 0, total_w = 0;
  double clock_ghz = 0;
  int values_per_cycle = 1;  ///< values the unit converts a cycle (a block unit: its block)
  double dynamic_w() const { return internal_w + switching_w; }
  /// Energy per converted value, pJ.
  double pj_per_value() const { return clock_ghz > 0 ? total_w / (clock_ghz * 1e9 * values_per_cycle) * 1e12 : 0; }
};

/// The "Total" row of `report_power`; throws vapr::Error naming `source` when it is absent.
PowerResult parse_power_report(std::string_view text, std::string_view source);

/// Runs OpenSTA's report_power on a finished run's netlist (run.run_dir/netlist_sta.v) at
/// `clock_ghz`, with `activity` on the input port bus `port` (bits port_<k>_ in the netlist;
/// every other input held at 0). Cached beside the netlist by a hash of the activity, clock,
/// template and tool version. Throws vapr::Error naming the log on failure.
PowerResult measure_power(const SynthResult& run, const SynthJob& job, const std::string& port,
                          const std::vector<BitActivity>& activity, double clock_ghz, const FlowSettings& settings);
/// The same with activity on several ports, and `input`'s values per cycle in the result.
PowerResult measure_power(const SynthResult& run, const SynthJob& job, const UnitInput& input, double clock_ghz,
                          const FlowSettings& settings);

/// A stimulus: FP32 bit patterns and where they came from.
struct Stimulus {
  std::string name;    ///< "tensors", "random"
  std::string source;  ///< file or generator
  std::vector<uint32_t> words;
};

/// One power figure: a unit of a library under a stimulus at a clock.
struct PowerPoint {
  std::string library, unit, format, stimulus;
  double clock_ghz = 0;
  double area_um2 = 0;
  double min_period_ps = 0;  ///< the netlist's STA figure (it is mapped at the sweep's map target)
  double mean_input_activity = 0;
  PowerResult power;
  std::string run_dir;
};

struct PowerSweep {
  std::string yosys_version, sta_version, git_revision, timestamp, command;
  double map_target_ps = 0;
  std::vector<Stimulus> stimuli;  ///< words dropped, names and sources kept
  std::vector<PowerPoint> points;
};

/// The unpipelined encoder and decoder of every representative format (sweep.h) on every
/// library of `options`, mapped as the area sweep maps them, under every stimulus at every
/// clock of kClockTargets.
PowerSweep run_power_sweep(const SweepOptions& options, const std::vector<Stimulus>& stimuli);

/// power.md, power.csv and power.json (schema vapr.power/1) in `dir`, atomically.
void write_power_report(const PowerSweep& sweep, const std::filesystem::path& dir);

}  // namespace vapr::synth
