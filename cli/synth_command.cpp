// `vapr synth`: synthesise one unit (unit, format, library, clock) or, with --all, the whole
// issue-7 sweep, writing reports/area_latency.{md,csv,json} and reports/synth/*.svg.
// Runs are cached by input hash under the work folder, so a rerun redoes only what changed.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <memory>

#include "cli/commands.h"
#include "cli/options.h"
#include "vapr/core/block_format.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/provenance.h"
#include "vapr/gpu_model/converter_timing.h"
#include "vapr/gpu_model/device_profile.h"
#include "vapr/synth/equivalence.h"
#include "vapr/synth/power.h"
#include "vapr/synth/report.h"
#include "vapr/synth/share_report.h"
#include "vapr/synth/sweep.h"

namespace vapr::cli {
namespace {

struct SynthArgs {
  bool all = false;
  std::string unit = "encode";
  std::string format = "e4m3fn";
  std::string library = "asap7";
  std::vector<std::string> libraries;
  double clock_ghz = 1.98;
  int pipe_regs = 0;
  bool decode = false;
  bool retime = false;
  bool check_equivalence = false;
  int per_sm = 32;
  int max_pipe_regs = 6;
  bool quiet = false;
  std::string work_dir, rtl_dir, liberty_dir, osu_lib, report_dir;
  std::string power;  // a .f32 stimulus, "random" or "tensors"; "" = no power
  bool power_report = false;
  bool share_report = false;
  std::string share_inputs;          // folder with power.json, area_latency.json, sim/; "" = reports/
  std::vector<std::string> devices;  // --share-report: profiles; empty = every shipped one
};

// --share-report: the committed figures against each device profile's die and power budget.
void write_share(const SynthArgs& a) {
  const std::filesystem::path inputs =
      a.share_inputs.empty() ? repo_root() / "reports" : std::filesystem::path(a.share_inputs);
  const std::filesystem::path timing_file = gpu_model::committed_converter_timing(inputs);
  synth::ShareInputs in;
  in.power_file = path_for_report(inputs / "power.json", repo_root());
  in.area_file = path_for_report(inputs / "area_latency.json", repo_root());
  in.timing_file = path_for_report(timing_file, repo_root());
  in.power = synth::read_power_points(inputs / "power.json", &in.power_provenance);
  in.configurable_area_um2 = synth::read_configurable_area(inputs / "area_latency.json");
  in.pipelined = synth::read_pipelined_netlists(inputs / "area_latency.json");
  // The block converters' costs, when scripts/synth/block_units.sh has written them.
  if (const std::filesystem::path blocks = inputs / "synth" / "block_units.csv"; std::filesystem::exists(blocks)) {
    in.blocks = synth::read_block_unit_costs(blocks);
    in.blocks_file = path_for_report(blocks, repo_root());
  }
  const gpu_model::ConverterTiming timing = gpu_model::load_converter_timing(timing_file);
  for (const char* name : synth::kRepresentative) {
    const gpu_model::ConverterTimingEntry& e = timing.entry_for(core::parse_format(name));
    if (e.unpack_lanes < 1)
      throw ConfigError(fmt::format("{}: {} has no unit lanes (sim/ writes them: vapr sim --sweep catalog)",
                                    timing_file.string(), name));
    if (e.pack_lanes != e.unpack_lanes)
      throw ConfigError(fmt::format("{}: {} packs {} lanes but unpacks {}; one lane count per unit expected",
                                    timing_file.string(), name, e.pack_lanes, e.unpack_lanes));
    in.units.push_back({name, e.unpack_lanes, e.pack_values_per_cycle, e.unpack_values_per_cycle});
  }
  const std::vector<std::string> names = a.devices.empty() ? gpu_model::shipped_device_names() : a.devices;
  for (const std::string& name : names) {
    const gpu_model::DeviceProfile p = gpu_model::find_device_profile(name);
    synth::ShareDevice d;
    d.name = p.name;
    d.description = p.description;
    d.process = p.process;
    d.file = path_for_report(p.file, repo_root());
    d.sms = static_cast<int>(p.sms.value);
    d.sm_clock_ghz = p.sm_clock_mhz.value / 1e3;
    if (p.die_sms) d.die_sms = static_cast<int>(p.die_sms->value);
    if (p.die_area_mm2) d.die_area_mm2 = p.die_area_mm2->value;
    if (p.board_power_w) d.board_power_w = p.board_power_w->value;
    in.devices.push_back(std::move(d));
  }
  const std::filesystem::path dir =
      a.report_dir.empty() ? default_output_dir("synth") : std::filesystem::path(a.report_dir);
  in.command = command_line();
  synth::write_share_report(in, dir, dir / "synth");
  fmt::print(
      "wrote {0}/share.{{md,csv,json}} and {0}/synth/share_*.svg ({1} devices x {2} formats x {3} power points read, "
      "{4} block formats)\n",
      dir.string(), in.devices.size(), in.units.size(), in.power.size(), in.blocks.size());
}

// --power: the committed tensor sample, uniform random words, or a .f32 file of FP32 values.
synth::Stimulus stimulus_named(const std::string& name) {
  if (name == "random")
    return {"random", "65536 uniform random FP32 words (mt19937_64, seed 0x5EEDF00D)", synth::random_stimulus(65536)};
  const std::filesystem::path file = name == "tensors"
                                         ? repo_root() / "synth" / "stimulus" / "box_panda_default_fp32.f32"
                                         : std::filesystem::path(name);
  return {name == "tensors" ? "tensors" : file.stem().string(),
          name == "tensors" ? "synth/stimulus/box_panda_default_fp32.f32: 8192 values of the five tensors, dumped by "
                              "the CPU backend (synth/stimulus/README.md)"
                            : file.string(),
          synth::read_stimulus(file)};
}

// The block units take an MX block format name (mxfp4, ...) for their element, or the element
// format itself.
core::FpFormat unit_format(synth::UnitKind kind, const std::string& name) {
  if (kind == synth::UnitKind::kNvfp4Quant || kind == synth::UnitKind::kNvfp4Dequant)
    return core::kE2M1Fn;  // one format
  if (kind != synth::UnitKind::kBlockQuant && kind != synth::UnitKind::kBlockDequant) return core::parse_format(name);
  for (const core::NamedBlockFormat& f : core::kBlockFormats)
    if (name == f.name || (name == "mxfp4e2m1" && f.format == core::kMxfp4)) {
      if (f.format.has_tensor_scale())
        throw ConfigError(fmt::format("--format {}: the block units implement the OCP MX formats only", name));
      return f.format.element;
    }
  return core::parse_format(name);
}

void run(const SynthArgs& a) {
  synth::SweepOptions opt;
  if (!a.work_dir.empty()) opt.flow.work_dir = a.work_dir;
  if (!a.rtl_dir.empty()) opt.rtl_dir = a.rtl_dir;
  if (!a.liberty_dir.empty()) opt.libraries.liberty_dir = a.liberty_dir;
  if (!a.osu_lib.empty()) opt.libraries.osu018_lib = a.osu_lib;
  if (a.per_sm < 1) throw ConfigError(fmt::format("--per-sm {}: expected at least 1", a.per_sm));
  if (a.clock_ghz <= 0) throw ConfigError(fmt::format("--clock-ghz {}: expected a positive frequency", a.clock_ghz));
  if (a.pipe_regs < 0 || a.max_pipe_regs < 0) throw ConfigError("--pipe-regs/--max-pipe-regs: expected >= 0");
  if (!a.quiet) opt.progress = [](const std::string& line) { fmt::print("{}\n", line), std::fflush(stdout); };

  if (a.share_report) {
    write_share(a);
    return;
  }
  if (a.power_report) {
    opt.only_libraries = a.libraries;
    synth::PowerSweep sweep = synth::run_power_sweep(opt, {stimulus_named("tensors"), stimulus_named("random")});
    sweep.command = "vapr synth --power-report" + (a.report_dir.empty() ? "" : " --report-dir " + a.report_dir);
    const std::filesystem::path dir =
        a.report_dir.empty() ? default_output_dir("synth") : std::filesystem::path(a.report_dir);
    synth::write_power_report(sweep, dir);
    fmt::print("wrote {}/power.{{md,csv,json}} ({} figures)\n", dir.string(), sweep.points.size());
    return;
  }
  if (a.all) {
    opt.only_libraries = a.libraries;
    opt.max_pipe_regs = a.max_pipe_regs;
    const synth::SweepResult sweep = synth::run_sweep(opt);
    synth::ReportOptions ro;
    ro.report_dir = a.report_dir.empty() ? default_output_dir("synth") : std::filesystem::path(a.report_dir);
    ro.plot_dir = ro.report_dir / "synth";
    ro.converters_per_sm = a.per_sm;
    synth::write_reports(sweep, ro);
    fmt::print("wrote {}/area_latency.{{md,csv,json}} and {}/*.svg ({} runs, {} cached)\n", ro.report_dir.string(),
               ro.plot_dir.string(), sweep.runs, sweep.cached_runs);
    return;
  }
  const synth::CellLibrary lib =
      synth::unpack_library(synth::find_library(opt.libraries, a.library), opt.flow.work_dir);
  synth::UnitSpec spec;
  spec.kind = synth::parse_unit(a.unit);
  spec.format = unit_format(spec.kind, a.format);
  spec.num_pipe_regs = a.pipe_regs;
  spec.decode = a.decode;
  spec.retimed = a.retime;
  if (!a.power.empty() && spec.kind != synth::UnitKind::kEncode && spec.kind != synth::UnitKind::kDecode &&
      !synth::is_block_unit(spec.kind))
    throw ConfigError(fmt::format(
        "--power: --unit {} has no stimulus mapping; use encode, decode, block-quant, block-dequant, nvfp4-quant or "
        "nvfp4-dequant",
        a.unit));
  if (a.check_equivalence && !a.retime)
    throw ConfigError("--check-equivalence: only a --retime netlist is checked against its RTL");
  if (a.retime && spec.kind != synth::UnitKind::kPipe)
    throw ConfigError(fmt::format("--retime: only --unit pipe has retimable registers (got --unit {})", a.unit));
  synth::SynthJob job = synth::make_unit_job(spec, lib, 1000.0 / a.clock_ghz, opt.rtl_dir);
  if (!job.clock_port.empty()) {
    const synth::Calibration cal = synth::calibrate(lib, opt.flow);
    job.input_delay_ps = cal.clk_to_q_ps;
    job.output_delay_ps = cal.setup_ps;
  }
  const synth::SynthResult r = synth::run_synthesis(job, opt.flow);
  fmt::print("{}: {}\n", job.label, r.from_cache ? "cached" : fmt::format("{:.1f} s", r.seconds));
  fmt::print("  area            {:.4f} um^2, {} cells ({} flops)\n", r.area_um2, r.cells, r.flops);
  fmt::print("  ABC delay       {:.1f} ps\n", r.abc_delay_ps);
  fmt::print("  STA worst path  {:.1f} ps arrival, {} -> {}\n", r.sta_arrival_ps, r.sta_startpoint, r.sta_endpoint);
  fmt::print("  STA min period  {:.1f} ps ({:.3f} GHz) against target {:.1f} ps: {}\n", r.sta_min_period_ps,
             1000.0 / r.sta_min_period_ps, job.target_ps, r.sta_slack_ps >= 0 ? "met" : "VIOLATED");
  if (r.sta_reg2reg_ps) fmt::print("  STA reg-to-reg  {:.1f} ps\n", *r.sta_reg2reg_ps);
  if (r.retime_mode) fmt::print("  retiming        ABC retime -M {}\n", r.retime_mode);
  fmt::print("  run folder      {}\n", r.run_dir.string());
  if (a.check_equivalence) {
    const synth::EquivalenceResult eq = synth::check_retimed_equivalence(job, r, opt.flow);
    fmt::print(
        "  equivalence     {} to the RTL over {} cycles from reset, outputs compared from cycle {} (bounded "
        "SAT proof{}){}\n",
        eq.equivalent ? "equivalent" : "NOT equivalent", eq.cycles, eq.compared_from, eq.from_cache ? ", cached" : "",
        eq.equivalent ? "" : "; counterexample in " + eq.log.string());
    if (!eq.equivalent) throw Error(fmt::format("{}: the retimed netlist differs from the RTL", job.label));
  }
  if (!a.power.empty()) {
    const synth::Stimulus st = stimulus_named(a.power);
    const synth::UnitInput input = synth::unit_input(spec.kind, spec.format, st.words);
    const synth::PowerResult p = synth::measure_power(r, job, input, a.clock_ghz, opt.flow);
    fmt::print(
        "  power           {:.4g} mW dynamic ({:.4g} internal + {:.4g} switching), {:.4g} uW leakage at {} GHz, "
        "stimulus {} ({} values)\n",
        p.dynamic_w() * 1e3, p.internal_w * 1e3, p.switching_w * 1e3, p.leakage_w * 1e6, a.clock_ghz, st.name,
        st.words.size());
    fmt::print("  energy          {:.4g} pJ per converted value\n", p.pj_per_value());
  }
}

}  // namespace

void add_synth_command(CLI::App& app) {
  auto args = std::make_shared<SynthArgs>();
  CLI::App* cmd = app.add_subcommand(
      "synth", "Synthesise converter units with Yosys+ABC and time them with OpenSTA (area/latency reports)");
  cmd->add_flag("--all", args->all,
                "Run the full sweep and write area_latency.{md,csv,json} and plots to --report-dir");
  cmd->add_option("--unit", args->unit,
                  "encode, decode, pack, unpack, pipe, multi (ignores --format), block-quant or block-dequant "
                  "(OCP MX, 32 elements), nvfp4-quant or nvfp4-dequant (16 elements; ignore --format)")
      ->capture_default_str();
  cmd->add_option("--format", args->format,
                  "Format name, e.g. e4m3fn, E5M10, bf16:rtz; block units: mxfp8e4m3 ... mxfp4 or the element")
      ->capture_default_str();
  cmd->add_option("--library", args->library, "osu018, nangate45 or asap7")->capture_default_str();
  cmd->add_option("--libraries", args->libraries, "--all: only these libraries");
  cmd->add_option("--clock-ghz", args->clock_ghz, "Target clock (ABC -D and the STA period)")->capture_default_str();
  cmd->add_option("--pipe-regs", args->pipe_regs, "--unit pipe and the block units: NumPipeRegs")
      ->capture_default_str();
  cmd->add_flag("--decode", args->decode, "--unit pipe: FPn -> FP32 direction");
  cmd->add_flag("--retime", args->retime,
                "--unit pipe: registers in one shift register before the datapath (PipeConfig RETIMED), moved "
                "into it by ABC's retiming");
  cmd->add_flag("--check-equivalence", args->check_equivalence,
                "--retime: prove the retimed netlist equal to the RTL over a bounded number of cycles (Yosys sat)");
  cmd->add_option("--per-sm", args->per_sm, "Converters per SM for the GPU-scale table")->capture_default_str();
  cmd->add_option("--max-pipe-regs", args->max_pipe_regs, "Deepest pipeline the depth search tries")
      ->capture_default_str();
  cmd->add_option("--work-dir", args->work_dir, "Cache and run folders (default: in the build tree)");
  cmd->add_option("--rtl-dir", args->rtl_dir, "Folder with the vapr_*.sv units");
  cmd->add_option("--liberty-dir", args->liberty_dir, "Folder with the ASAP7 and Nangate45 .lib.gz files");
  cmd->add_option("--osu-lib", args->osu_lib, "osu018_stdcells.lib");
  add_path_option(cmd, "--report-dir", &args->report_dir,
                  "--all: where area_latency.* go (default: build/reports/synth/)");
  cmd->add_option("--power", args->power,
                  "--unit encode, decode or a block unit: also report power (OpenSTA report_power, "
                  "input activity measured on a stimulus): tensors (the committed tensor sample), random, or a .f32 "
                  "file of FP32 values");
  cmd->add_flag("--power-report", args->power_report,
                "Power and energy per value of every representative encoder and decoder, tensors and random "
                "stimuli, at 1.3 / 1.545 / 1.98 GHz: power.{md,csv,json} in --report-dir");
  cmd->add_flag("--share-report", args->share_report,
                "What the converters cost an SM, a die and a power budget, per device profile: share.{md,csv,json} "
                "in --report-dir and plots in its synth/ (reads power.json, area_latency.json and "
                "sim/converter_timing_catalog_h100_sxm5_80gb.json from --share-inputs; runs no tool)");
  add_path_option(cmd, "--share-inputs", &args->share_inputs,
                  "--share-report: folder of its inputs (default: reports/)");
  cmd->add_option("--devices", args->devices, "--share-report: device profiles (default: every shipped one)");
  cmd->add_flag("--quiet", args->quiet, "No progress lines");
  cmd->callback([args] { run(*args); });
}
VAPR_REGISTER_COMMAND(160, add_synth_command);

}  // namespace vapr::cli
