// One synthesis run: Yosys 0.23 + ABC map an RTL top module to a Liberty library at a target
// delay, OpenSTA times the mapped netlist, and the figures are parsed from both tools' output.
//
// Results are cached by a hash of everything that can change them (RTL file contents,
// parameters, Liberty contents, script templates, tool versions, timing settings), so a rerun
// re-synthesises only what changed. Each run keeps its scripts, logs and netlist in its own
// folder under the work folder, which is what the report links to.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "vapr/core/provenance.h"
#include "vapr/synth/cell_library.h"

namespace vapr::synth {

/// Programs and folders the flow uses.
struct FlowSettings {
  std::filesystem::path yosys = "yosys";
  std::filesystem::path sta = "sta";
  std::filesystem::path script_dir;  ///< synth/scripts (the templates)
  std::filesystem::path work_dir;    ///< cache, unpacked libraries, per-run folders
  int timeout_s = 1800;              ///< per tool invocation
};

/// The build's default settings (tool paths found by CMake, folders in the build tree).
FlowSettings default_flow_settings();

/// What to synthesise. Library paths must be plain files (see unpack_library).
struct SynthJob {
  std::string label;  ///< names the run folder, e.g. "asap7-encode-E4M3"
  std::string top;
  std::vector<std::filesystem::path> sources;                   ///< read in this order (package first)
  std::vector<std::pair<std::string, std::string>> parameters;  ///< top-level overrides
  CellLibrary library;
  double target_ps = 1000;     ///< ABC -D and the STA clock period, in ps
  std::string clock_port;      ///< empty: combinational (a virtual clock times the ports)
  double input_delay_ps = 0;   ///< launch overhead at the inputs (clock-to-Q)
  double output_delay_ps = 0;  ///< capture overhead at the outputs (setup)
  /// When set, ABC retimes the flip-flops clocked by clock_port and enabled by this net
  /// (synth_retime.ys.in: `abc -clk`), and no others: vapr_cast_pipe's PipeConfig RETIMED
  /// data registers, enabled by in_ready_o. Its valid bits (reset, flushed) stay where they are.
  std::optional<std::string> retime_enable;
};

/// Figures from one run. Times are in ps, areas in um^2 (Liberty area unit of all three libs).
struct SynthResult {
  std::string hash;  ///< cache key (16 hex digits)
  std::filesystem::path run_dir;
  bool from_cache = false;
  double area_um2 = 0;                           ///< Yosys `stat -liberty` chip area
  int cells = 0;                                 ///< mapped cell count
  int flops = 0;                                 ///< sequential cells among them
  double abc_delay_ps = 0;                       ///< ABC's `stime` delay of the mapped logic (retimed: the datapath's)
  double sta_arrival_ps = 0;                     ///< OpenSTA: data arrival time of the worst path
  double sta_slack_ps = 0;                       ///< OpenSTA: its slack against target_ps
  double sta_min_period_ps = 0;                  ///< target_ps - slack: shortest period this netlist meets
  std::optional<double> sta_reg2reg_ps;          ///< worst register-to-register requirement, if any
  std::optional<double> sta_reg2reg_arrival_ps;  ///< that path's arrival (clock-to-Q + logic)
  std::string sta_startpoint, sta_endpoint;      ///< of the worst path
  double seconds = 0;                            ///< wall time of the run (0 when cached)
  int retime_mode = 0;  ///< ABC `retime -M` of a retimed run (5, or 4 as fallback); 0 otherwise
};

/// Runs (or fetches from the cache) one job. Throws vapr::Error naming the log on failure.
SynthResult run_synthesis(const SynthJob& job, const FlowSettings& settings);

/// "Yosys 0.23 (git sha1 ...)" and "OpenSTA 2.0.17": first lines of the tools' version output.
std::string yosys_version(const FlowSettings& settings);
std::string sta_version(const FlowSettings& settings);

// Parsers, exposed for tests. Each throws vapr::Error naming `source` when the figure is absent.

/// Area and cell count from `stat -liberty` text (the last module's "Chip area" line).
std::pair<double, int> parse_yosys_stat(std::string_view text, std::string_view source);
/// ABC's delay in ps: the last "Delay = X ps" of the Yosys log.
double parse_abc_delay(std::string_view text, std::string_view source);

/// One OpenSTA path report.
struct StaPath {
  double arrival = 0;   ///< data arrival time (library time unit)
  double required = 0;  ///< data required time
  double slack = 0;
  std::string startpoint, endpoint;
};
/// The path in an OpenSTA `report_checks` section; nullopt for "No paths found."
std::optional<StaPath> parse_sta_path(std::string_view text, std::string_view source);

/// Names of the cells in a Liberty file that hold state (an `ff` or `latch` group).
std::vector<std::string> sequential_cells(const std::filesystem::path& liberty);

/// Rewrites Yosys's `assign { a, b } = { c, 2'b01 };` (which OpenSTA 2.0 cannot read) as
/// one single-bit assign per net; the netlist must have single-bit nets (splitnets -ports).
/// Throws vapr::Error naming `source` when the two sides' widths differ.
std::string split_concat_assigns(std::string_view netlist, std::string_view source);

/// 64-bit FNV-1a, the cache's hash (one definition, in core/provenance.h).
using vapr::fnv1a64;

}  // namespace vapr::synth
