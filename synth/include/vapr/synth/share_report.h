// What the converters cost an SM, a die and a power budget: the measured
// area and power of the fixed units (power.json, schema vapr.power/1) and the configurable
// unit (area_latency.json), times the converters one SM needs to keep up with its load/store
// path (the SystemC model's unit lanes and sustained values per cycle), against each device
// profile's published die area, SM count and power budget.
//
// Every figure is arithmetic on those inputs; the rules are stated in the report:
//   converters per SM   = the sim unit's lanes for the format at the LSU's 32 values a cycle
//                         (one encoder and one decoder per lane: stores and loads both convert)
//   power at a clock f  = sustained values/cycle x f x (dynamic energy per value, from OpenSTA
//                         at 1.98 GHz: dynamic power / 1.98e9) + lanes x leakage; the encoder
//                         (store, the dearer direction) and the decoder (load) apart
//   an SM               = no vendor publishes an SM's area; die area / SMs on the full die is an
//                         upper bound on it, so the share of one SM is at least the share of the die
//   per die             = area: per SM x the full die's SMs (every SM carries the units, enabled
//                         or not); power: per SM x the SMs in use, all converting at full rate
//   pipelined area      = the same lanes of the cheapest retimed vapr_cast_pipe netlist in the
//                         sweep's depth table (fewest registers, then least area) whose OpenSTA
//                         period fits the device's SM clock, flops included (area_latency.json)
//   block converters    = one vapr_block_quant and one vapr_block_dequant per SM (a block of 32
//                         values a cycle each); power = 32 x f x their energy per value; beside
//                         them the 32 plain element converters a path without a scale needs
// The libraries are not the dies' processes (stated per row), so shares are an order of
// magnitude. The configurable unit's power was not measured; it is compared on area only.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "vapr/synth/power.h"

namespace vapr::synth {

/// One device profile's chip facts (gpu_model/devices/*.yaml), copied by the caller.
struct ShareDevice {
  std::string name, description, process;
  int sms = 0;                 ///< in use
  std::optional<int> die_sms;  ///< on the full die
  double sm_clock_ghz = 0;
  std::optional<double> die_area_mm2;   ///< absent where unpublished
  std::optional<double> board_power_w;  ///< TDP or power-mode budget
  std::string file;
};

/// The SystemC model's converter unit for one format (sim's converter timing table).
struct ShareUnit {
  std::string format;  ///< the representative format it stands for (kRepresentative)
  int lanes = 0;       ///< converters the unit holds (slices x values per word)
  double store_values_per_cycle = 0, load_values_per_cycle = 0;  ///< sustained (pack, unpack)
};

/// A pipelined converter netlist from the sweep's depth table (area_latency.json).
struct PipelinedNetlist {
  std::string library;
  std::string format;        ///< canonical format name
  bool decode = false;       ///< FPn -> FP32
  int registers = 0;         ///< NumPipeRegs (0: the unpipelined unit met the period)
  double area_um2 = 0;       ///< flops included
  double min_period_ps = 0;  ///< OpenSTA's shortest period, every path register to register
};

/// One block converter pair on ASAP7, unpipelined (scripts/synth/block_units.sh's CSV): each
/// unit takes one block a cycle, 32 values (OCP MX, the load/store path's rate: one quantiser
/// for stores and one dequantiser for loads per SM) or 16 (NVFP4: two of each per SM).
struct BlockUnitCost {
  std::string format;        ///< e.g. "mxfp4", "nvfp4"
  std::string element;       ///< its element format, e.g. "e2m1fn"
  int values_per_cycle = 0;  ///< one block a cycle: 32 (OCP MX) or 16 (NVFP4)
  double quant_um2 = 0, dequant_um2 = 0;
  double quant_sta_ps = 0, dequant_sta_ps = 0;
  /// OpenSTA total power / values a second; none where the CSV leaves it empty (not measured).
  std::optional<double> quant_pj_per_value, dequant_pj_per_value;
  double plain_encoders_um2 = 0, plain_decoders_um2 = 0;  ///< values_per_cycle plain element converters
};

struct ShareInputs {
  std::vector<ShareDevice> devices;
  std::vector<ShareUnit> units;
  std::vector<PipelinedNetlist> pipelined;      ///< read_pipelined_netlists(); may be empty
  std::vector<PowerPoint> power;                ///< read_power_points()
  std::optional<double> configurable_area_um2;  ///< vapr_cast_multi on ASAP7
  std::vector<BlockUnitCost> blocks;            ///< read_block_unit_costs(); may be empty
  std::string power_file, area_file, timing_file, power_provenance, command, blocks_file;
};

/// The rows of block_units.csv, quantiser and dequantiser paired per format; throws
/// vapr::ConfigError naming the file, line and column of a bad row or a format missing a direction.
std::vector<BlockUnitCost> read_block_unit_costs(const std::filesystem::path& file);

/// The points of a power.json (schema vapr.power/1); throws vapr::ConfigError naming the file
/// and the field when it is not one.
std::vector<PowerPoint> read_power_points(const std::filesystem::path& file, std::string* provenance = nullptr);

/// The depth table's netlists that met their period (pipeline_depth rows with a
/// measured_registers figure) from an area_latency.json; throws vapr::ConfigError naming the
/// file and the field when a row lacks one.
std::vector<PipelinedNetlist> read_pipelined_netlists(const std::filesystem::path& file);

/// vapr_cast_multi's ASAP7 area from an area_latency.json; nullopt when it holds none.
std::optional<double> read_configurable_area(const std::filesystem::path& file);

/// share.md, share.csv, share.json (schema vapr.converter-share/1) in `dir` and the plots
/// share_area_vs_width.svg and share_power_vs_width.svg (with their .gp and .dat) in
/// `plot_dir`, all atomically. Throws vapr::ConfigError when an input misses a figure the
/// table needs (a format without power points, a device without a clock).
void write_share_report(const ShareInputs& inputs, const std::filesystem::path& dir,
                        const std::filesystem::path& plot_dir, const std::string& gnuplot = "gnuplot");

}  // namespace vapr::synth
