// `vapr sim`: runs the SystemC cycle-level model of converter units in one SM's memory path
// (sim/) for one configuration and prints a table (or JSON), or sweeps converter
// configurations and writes the vapr.converter-timing/1 table that gpu_model/ reads.
#include <fmt/format.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/options.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/catalog.h"
#include "vapr/core/error.h"
#include "vapr/sim/block_timing.h"
#include "vapr/sim/converter_timing.h"
#include "vapr/sim/sim_config.h"

namespace vapr::cli {
namespace {

struct SimOptions {
  std::string device = "h100_sxm5_80gb";
  std::string placement = "lsu";
  std::string direction = "load";
  std::string format = "e4m3fn";
  int lanes = 32, pipe_regs = 1, units = 1, warps = 0, loads_in_flight = 4;
  uint64_t elements = 1u << 18;
  bool measured_bandwidth = false, l2_resident = false, json = false;
  double sm_ops_per_value = -1;
  std::string sweep;  // "", catalog, pipeline
  std::string out;
  std::string wave;  // FST of the converter slices; "" = none
  uint64_t wave_cycles = 2000;
  std::string block;  // "", an MX format or "all": the block converters instead of the memory path
  uint64_t blocks = 4096;
  bool sink_stalls = false;
};

// --block: the block converters (OCP MX, NVFP4) clocked by SystemC; a table (or JSON), or with --out
// the files block_timing[_sink_stalls].{json,md}.
void run_blocks(const SimOptions& o) {
  const std::string& command = command_line();
  const std::vector<std::string> formats =
      o.block == "all" ? sim::block_unit_formats() : std::vector<std::string>{o.block};
  std::vector<sim::BlockUnitTiming> runs;
  for (const std::string& f : formats) {
    runs.push_back(sim::measure_block_unit(f, o.blocks, o.sink_stalls));
    fmt::print(stderr, "  {}: quant {} / dequant {} cycles, {} mismatches\n", f, runs.back().quant.cycles,
               runs.back().dequant.cycles, runs.back().mismatches);
  }
  const std::string json = sim::block_timing_json(runs, command);
  const std::string md = sim::block_timing_markdown(runs, command);
  if (o.out.empty()) {
    std::fputs(o.json ? json.c_str() : md.c_str(), stdout);
  } else {
    const std::string stem = o.out + (o.sink_stalls ? "/block_timing_sink_stalls" : "/block_timing");
    write_files_atomically({{stem + ".json", json}, {stem + ".md", md}});
    fmt::print("wrote {0}.json and {0}.md\n", stem);
  }
  uint64_t mismatches = 0;
  for (const sim::BlockUnitTiming& r : runs) mismatches += r.mismatches;
  if (mismatches) throw Error(fmt::format("sim --block: {} values differ from vapr::core", mismatches));
}

void print_result(const sim::SimResult& r) {
  const auto& c = r.config;
  fmt::print("vapr sim: {} on {}, placement {}, {} elements\n", r.format_name, c.device, sim::to_string(c.placement),
             c.stream.elements);
  if (c.placement == sim::Placement::kLsu)
    fmt::print(
        "converter: {} lanes/cycle requested, {} slices x {} values = {} lanes; {} pipeline "
        "registers; {} unit(s) per SM\n"
        "unit alone (unpack): latency {} cycles, {:.2f} values/cycle sustained\n",
        c.converter.lanes_per_cycle, r.unit.slices, r.unit.values_per_word, r.unit.lanes, c.converter.pipe_regs,
        c.converter.units_per_sm, r.unit.latency_cycles, r.unit.values_per_cycle);
  fmt::print("{:<7} {:>10} {:>10} {:>11} {:>9} {:>10} {:>10} {:>10} {:>9}\n", "phase", "cycles", "values/cyc",
             "DRAM bytes", "vs FP32", "cvt instr", "issue stl", "conv stall", "ld lat");
  for (const auto& p : r.phases)
    fmt::print("{:<7} {:>10} {:>10.3f} {:>11} {:>9.3f} {:>10} {:>10} {:>10} {:>9.1f}\n", p.direction, p.cycles,
               p.values_per_cycle, p.dram_bytes, p.bytes_vs_fp32, p.cvt_instructions, p.issue_stall_cycles,
               p.converter_stall_cycles, p.mean_load_latency_cycles);
  if (r.values_checked)
    fmt::print("data check: {} values and words compared with the library, {} mismatches\n", r.values_checked,
               r.mismatches);
  fmt::print("simulation speed: {} cycles in {:.3f} s = {:.0f} cycles/s, {:.0f} values/s\n", r.simulated_cycles,
             r.wall_seconds, r.cycles_per_second, r.values_per_second);
}

void progress(const sim::TimingRecord& r, void*) {
  fmt::print(stderr, "  {} lanes {} regs {} units {}: load {} cycles\n", r.converter.format,
             r.converter.lanes_per_cycle, r.converter.pipe_regs, r.converter.units_per_sm,
             r.lsu_load.phases.at(0).cycles);
}

void run_sweep(const SimOptions& o, const std::string& command) {
  sim::TimingSweep s;
  s.device = o.device;
  s.measured_bandwidth = o.measured_bandwidth;
  s.stream.elements = o.elements;
  s.stream.warps = o.warps;
  s.stream.loads_in_flight = o.loads_in_flight;
  if (o.sweep == "catalog") {
    for (const auto& e : core::kCatalog) s.formats.emplace_back(e.name);
    s.lanes_per_cycle = {o.lanes};
    s.pipe_regs = {o.pipe_regs};
    s.units_per_sm = {o.units};
  } else if (o.sweep == "pipeline") {
    s.formats = {o.format};
    s.lanes_per_cycle = {4, 8, 16, 32};
    s.pipe_regs = sim::available_pipe_regs();
    s.units_per_sm = {1, 2};
  } else {
    throw ConfigError(fmt::format("--sweep '{}': expected catalog or pipeline", o.sweep));
  }
  const sim::TimingTable table = sim::run_timing_sweep(s, progress, nullptr);
  const std::string json = sim::timing_json(table, command);
  const std::string md = sim::timing_markdown(table, command);
  if (o.out.empty()) {
    std::fputs(o.json ? json.c_str() : md.c_str(), stdout);
    return;
  }
  const std::string stem = fmt::format("{}/converter_timing_{}_{}", o.out, o.sweep, o.device);
  write_files_atomically({{stem + ".json", json}, {stem + ".md", md}});
  fmt::print("wrote {0}.json and {0}.md\n", stem);
}

}  // namespace

void add_sim_command(CLI::App& app) {
  auto opts = std::make_shared<SimOptions>();
  CLI::App* cmd =
      app.add_subcommand("sim",
                         "Cycle-level SystemC model (Verilated RTL converters in one SM's load/store path, L2 "
                         "slice, DRAM channel): run one configuration, or --sweep to write converter timing JSON");
  cmd->add_option("--device", opts->device, "device profile name or YAML path")->capture_default_str();
  cmd->add_option("--placement", opts->placement, "none (FP32), lsu (converter units), sm (SM instructions)")
      ->capture_default_str();
  cmd->add_option("--direction", opts->direction, "load, store or store-load (data check)")->capture_default_str();
  cmd->add_option("--format", opts->format, "storage format (vapr format name)")->capture_default_str();
  add_whole_option(cmd, "--lanes", &opts->lanes, 1, 1024, "FP32 values per cycle per converter unit (default 32)");
  add_whole_option(cmd, "--pipe-regs", &opts->pipe_regs, 0, 16, "pipeline registers per slice (default 1)");
  add_whole_option(cmd, "--units", &opts->units, 1, 64, "converter units per SM (default 1)");
  add_whole_option(cmd, "--elements", &opts->elements, 1, int64_t{1} << 32, "tensor elements (default 2^18)");
  add_whole_option(cmd, "--warps", &opts->warps, 0, 64, "resident warps (0: device maximum)");
  add_whole_option(cmd, "--loads-in-flight", &opts->loads_in_flight, 1, 64, "independent loads per warp (default 4)");
  add_finite_option(
      cmd, "--sm-ops-per-value", &opts->sm_ops_per_value, 0, 1000,
      "placement sm: thread instructions per converted value, in [0, 1000] (default: 1 native, 8 emulated)");
  cmd->add_flag("--measured-bandwidth", opts->measured_bandwidth,
                "use the profile's measured copy bandwidth instead of the published peak");
  cmd->add_flag("--l2-resident", opts->l2_resident, "the tensor is already in L2");
  cmd->add_flag("--json", opts->json, "print JSON");
  cmd->add_option("--sweep", opts->sweep, "catalog (21 formats) or pipeline (lanes x regs x units for --format)");
  cmd->add_option("--out", opts->out, "--sweep: folder for converter_timing_<sweep>_<device>.{json,md}");
  cmd->add_option("--wave", opts->wave,
                  "write every signal of the converter slices (Verilated RTL) for the first "
                  "--wave-cycles cycles to this FST file (placement lsu; view with gtkwave FILE)");
  add_whole_option(cmd, "--wave-cycles", &opts->wave_cycles, 1, 100'000'000,
                   "--wave: SM clock cycles to record from the start, reset included (default 2000)");
  cmd->add_option("--block", opts->block,
                  "a block format (mxfp8e4m3, mxfp8e5m2, mxfp6e2m3, mxfp6e3m2, mxfp4, nvfp4) or 'all': time the block "
                  "quantiser and dequantiser (Verilated RTL) instead of the memory path; --out writes "
                  "block_timing[_sink_stalls].{json,md}");
  add_whole_option(cmd, "--blocks", &opts->blocks, 1, int64_t{1} << 20,
                   "--block: blocks (32 values, NVFP4 16; default 4096)");
  cmd->add_flag("--sink-stalls", opts->sink_stalls, "--block: the sink takes a result every other cycle only");
  cmd->callback([opts, cmd] {
    const SimOptions& o = *opts;
    if (!o.block.empty()) {
      if (!o.sweep.empty() || !o.wave.empty())
        throw ConfigError("sim: --block does not combine with --sweep or --wave");
      run_blocks(o);
      return;
    }
    if (!o.sweep.empty()) {
      if (!o.wave.empty()) throw ConfigError("sim: --wave records one run; it does not combine with --sweep");
      std::string command = "vapr sim";
      for (const auto& [name, value] : std::vector<std::pair<std::string, std::string>>{
               {"--sweep", o.sweep}, {"--device", o.device}, {"--elements", std::to_string(o.elements)}})
        command += " " + name + " " + value;
      if (o.sweep == "pipeline") command += " --format " + o.format;
      if (o.measured_bandwidth) command += " --measured-bandwidth";
      (void)cmd;
      run_sweep(o, command);
      return;
    }
    sim::SimConfig c;
    c.device = o.device;
    c.placement = sim::parse_placement(o.placement);
    c.converter = {o.format, o.lanes, o.pipe_regs, o.units};
    c.stream.elements = o.elements;
    c.stream.direction = sim::parse_direction(o.direction);
    c.stream.warps = o.warps;
    c.stream.loads_in_flight = o.loads_in_flight;
    c.path = sim::from_device(gpu_model::find_device_profile(o.device), o.measured_bandwidth);
    c.path.l2_resident = o.l2_resident;
    c.path.sm_ops_per_value = o.sm_ops_per_value;
    const sim::SimResult r = sim::simulate(c, {o.wave, o.wave_cycles});
    if (o.json) {
      fmt::print("{}\n", sim::result_json(r));
    } else {
      print_result(r);
      if (!o.wave.empty())
        fmt::print("waveform: {} (first {} cycles of the converter slices; gtkwave {})\n", o.wave, o.wave_cycles,
                   o.wave);
    }
  });
}
VAPR_REGISTER_COMMAND(170, add_sim_command);

}  // namespace vapr::cli
