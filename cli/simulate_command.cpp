// `vapr simulate`: FP32 kernel traces x precision configurations x device profiles through the
// memory-traffic model (gpu_model/simulation.h); prints the speedup table, writes the report
// files (gpu_model/simulation_report.h).
//
// Defaults are the repository's own data, found under the repository root: the current
// directory when it is a vapr checkout (it has traces/ or configs/precision/), else the source
// tree this binary was built from (as gpu_model finds its device profiles):
//   traces      traces/h100/*fp32*.trace.json (the planner's captures: <env>_<seeds>_fp32)
//   precision   configs/precision/vapr_default.yaml
//   devices     every profile in gpu_model/devices/
//   converter   reports/sim/converter_timing_catalog_h100_sxm5_80gb.json (`vapr sim --sweep`)
//   out         reports/simulate/
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/model_options.h"
#include "cli/options.h"
#include "vapr/core/plot.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/error.h"
#include "vapr/core/precision_config.h"
#include "vapr/core/trace.h"
#include "vapr/gpu_model/converter_timing.h"
#include "vapr/gpu_model/device_profile.h"
#include "vapr/gpu_model/emulated_run.h"
#include "vapr/gpu_model/launch_fit.h"
#include "vapr/gpu_model/simulation.h"
#include "vapr/gpu_model/simulation_report.h"
#include "vapr/gpu_model/sm_scaling.h"

namespace vapr::cli {
namespace {

namespace fs = std::filesystem;
using gpu_model::Placement;

struct SimulateArgs {
  std::vector<std::string> traces, precisions, devices, batch_traces;
  std::string trace_device, converter, placement = "lsu", out, emulated, issue_demand, sm_scaling = "occupancy";
  ModelTermArgs model_terms;
  double l2_fraction = gpu_model::ModelOptions{}.l2_usable_fraction;
  double overlap = gpu_model::ModelOptions{}.overlap;
  double launch_us = gpu_model::ModelOptions{}.launch_us;
  bool peak_bandwidth = false;
  bool quiet = false;
};

constexpr std::string_view kTraceLayout =
    "traces/h100/<env>_<seeds>_fp32.trace.json (schema vapr.trace/1, source fields gpu, env, seeds, ik_seeds, "
    "to_seeds, storage), captured from the planner on the GPU";

// A trace file (.trace.json or .trace.json.gz) whose name says FP32.
bool is_fp32_trace_name(const fs::path& p) {
  return core::is_trace_file_name(p) && p.filename().string().find("fp32") != std::string::npos;
}

// FP32 trace files under `dir` and its subfolders, sorted.
std::vector<fs::path> fp32_traces_under(const fs::path& dir) {
  std::vector<fs::path> found;
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    if (entry.is_regular_file() && is_fp32_trace_name(entry.path())) found.push_back(entry.path());
  std::sort(found.begin(), found.end());
  return found;
}

// The batch-size traces: one environment's FP32 traces at distinct (IK, TO) seed counts. By
// default the batch sweeps of traces/ (<gpu>_sweep/ and <gpu>_model/sweep/) with the same
// environment's default and large traces beside them; "none" turns the section off.
// `loaded`: traces read already (the --trace ones), served from memory instead of read again.
std::vector<gpu_model::SimulationTrace> batch_traces(const std::vector<std::string>& args, const fs::path& root,
                                                     const std::string& trace_device,
                                                     const std::vector<gpu_model::SimulationTrace>& loaded) {
  if (args.size() == 1 && args[0] == "none") return {};
  std::vector<fs::path> files;
  const bool defaulted = args.empty();
  if (defaulted) {
    const fs::path traces = root / "traces";
    if (!fs::is_directory(traces)) return {};
    std::vector<fs::path> sweeps, singles;
    for (const auto& entry : fs::directory_iterator(traces)) {
      const std::string name = entry.path().filename().string();
      if (!entry.is_directory()) continue;
      if (name.ends_with("_sweep")) sweeps.push_back(entry.path());
      if (name.ends_with("_model") && fs::is_directory(entry.path() / "sweep"))
        sweeps.push_back(entry.path() / "sweep");
      if (fs::exists(traces / (name + "_sweep")))
        singles.push_back(entry.path());  // traces/h100 beside traces/h100_sweep
    }
    std::sort(sweeps.begin(), sweeps.end());
    for (const fs::path& d : sweeps)
      for (const fs::path& f : fp32_traces_under(d)) files.push_back(f);
    if (files.empty()) return {};
    std::sort(singles.begin(), singles.end());
    for (const fs::path& d : singles)
      for (const auto& entry : fs::directory_iterator(d))
        if (entry.is_regular_file() && is_fp32_trace_name(entry.path())) files.push_back(entry.path());
  } else {
    for (const std::string& a : args) {
      if (fs::is_directory(a)) {
        const std::vector<fs::path> found = fp32_traces_under(a);
        if (found.empty())
          throw ConfigError(fmt::format("--batch-traces {}: no FP32 traces (*fp32*.trace.json[.gz]) under it", a));
        files.insert(files.end(), found.begin(), found.end());
      } else if (fs::exists(a)) {
        files.emplace_back(a);
      } else {
        throw ConfigError(fmt::format("--batch-traces {}: no such file or folder", a));
      }
    }
  }
  // One environment (the first sweep trace's), one trace per seed pair (the first found).
  std::vector<gpu_model::SimulationTrace> out;
  std::set<std::pair<int, int>> seen;
  std::string env;
  for (const fs::path& f : files) {
    const auto same = std::find_if(loaded.begin(), loaded.end(),
                                   [&](const gpu_model::SimulationTrace& l) { return fs::path(l.file) == f; });
    gpu_model::SimulationTrace t = same != loaded.end() ? *same : gpu_model::load_simulation_trace(f, trace_device);
    if (t.ik_seeds <= 0 || t.to_seeds <= 0) {
      if (defaulted) continue;
      throw ConfigError(fmt::format("--batch-traces {}: the trace's source has no ik_seeds / to_seeds", f.string()));
    }
    if (env.empty()) env = t.env;
    if (t.env != env) {
      if (defaulted) continue;
      throw ConfigError(
          fmt::format("--batch-traces {}: environment '{}', but the first trace's is '{}'; give one "
                      "environment's traces",
                      f.string(), t.env, env));
    }
    if (seen.insert({t.ik_seeds, t.to_seeds}).second) out.push_back(std::move(t));
  }
  return out;
}

// --trace arguments: files as they are, folders expanded to their *fp32*.trace.json files.
std::vector<fs::path> trace_files(const std::vector<std::string>& args, const fs::path& root) {
  const bool defaulted = args.empty();
  const std::vector<std::string> given =
      defaulted ? std::vector<std::string>{(root / "traces" / "h100").string()} : args;
  std::vector<fs::path> files;
  for (const std::string& a : given) {
    if (fs::is_directory(a)) {
      std::vector<fs::path> found;
      for (const auto& entry : fs::directory_iterator(a))
        if (entry.is_regular_file() && is_fp32_trace_name(entry.path())) found.push_back(entry.path());
      std::sort(found.begin(), found.end());
      if (found.empty())
        throw ConfigError(
            fmt::format("{}: no FP32 traces (*fp32*.trace.json[.gz]) in this folder; expected {}. Point "
                        "--trace at trace files or a folder of them",
                        a, kTraceLayout));
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::exists(a)) {
      files.emplace_back(a);
    } else if (defaulted) {
      throw ConfigError(
          fmt::format("no traces: {} does not exist. Expected {}; until they are committed, pass "
                      "--trace FILE|DIR (a trace of `vapr trace` schema vapr.trace/1)",
                      a, kTraceLayout));
    } else {
      throw ConfigError(fmt::format("--trace {}: no such file or folder", a));
    }
  }
  return files;
}

// --precision: a vapr.precision/1 file, or the name of a shipped one in configs/precision/.
fs::path precision_file(const std::string& arg, const fs::path& root) {
  if (fs::exists(arg)) return arg;
  const fs::path shipped = root / "configs" / "precision" / (arg + ".yaml");
  if (fs::exists(shipped)) return shipped;
  std::string names;
  if (fs::is_directory(root / "configs" / "precision"))
    for (const auto& entry : fs::directory_iterator(root / "configs" / "precision"))
      if (entry.path().extension() == ".yaml") names += (names.empty() ? "" : ", ") + entry.path().stem().string();
  throw ConfigError(fmt::format("--precision {}: no such file, nor a shipped configuration (shipped: {})", arg,
                                names.empty() ? "none" : names));
}

double checked(const char* option, double value, double lo, double hi) {
  if (!std::isfinite(value) || value < lo || value > hi)
    throw ConfigError(fmt::format("{} {}: expected a finite number in [{}, {}]", option, value, lo, hi));
  return value;
}

void run_simulate(const SimulateArgs& a, const std::string& command) {
  const fs::path root = repo_root();
  auto progress = [&a](const std::string& line) {
    if (!a.quiet) fmt::print(stderr, "{}\n", line), std::fflush(stderr);
  };

  gpu_model::SimulationInputs in;
  in.options.placement = a.placement == "sm" ? Placement::kSmInstructions : Placement::kLoadStoreUnit;
  in.options.l2_usable_fraction = checked("--l2-fraction", a.l2_fraction, 0.0, 1.0);
  in.options.overlap = checked("--overlap", a.overlap, 0.0, 1.0);
  in.options.launch_us = checked("--launch-us", a.launch_us, 0.0, 1e6);
  in.options.measured_bandwidth = !a.peak_bandwidth;
  in.options.sm_scaling = a.sm_scaling == "linear" ? gpu_model::SmScaling::kLinear : gpu_model::SmScaling::kOccupancy;
  // The memory terms, and the fixed time per call fitted on measured traces when committed.
  in.launch_fit_file = apply_model_term_options(a.model_terms, root, &in.options);
  // The per-kernel issue demands fitted on MPS slices (`vapr validate-slices`), when committed.
  const fs::path fitted = root / "reports" / "validation" / "slices" / "fit.json";
  if (a.issue_demand != "none" && (!a.issue_demand.empty() || fs::exists(fitted))) {
    in.issue_demand_file = a.issue_demand.empty() ? fitted.string() : a.issue_demand;
    in.options.issue_demand = gpu_model::read_issue_demand(in.issue_demand_file);
  }

  // Where the traces are first (no traces yet is the likeliest problem), then the cheap inputs,
  // so a typo fails before the traces are read.
  const std::vector<fs::path> trace_paths = trace_files(a.traces, root);
  const std::vector<std::string> device_names = a.devices.empty() ? gpu_model::shipped_device_names() : a.devices;
  for (const std::string& d : device_names) in.devices.push_back(gpu_model::find_device_profile(d));
  in.converter_file =
      a.converter.empty() ? gpu_model::committed_converter_timing(root / "reports").string() : a.converter;
  const gpu_model::ConverterTiming timing = gpu_model::load_converter_timing(in.converter_file);
  in.block_timing_file = timing.blocks_file;
  std::set<std::string> names;
  for (const std::string& p : a.precisions.empty() ? std::vector<std::string>{"vapr_default"} : a.precisions) {
    gpu_model::SimulationConfig c;
    const fs::path file = precision_file(p, root);
    c.file = file.string();
    c.config = core::load_precision_config(file);
    if (names.count(c.config.name)) c.config.name = file.stem().string();  // two files, one name: tell them apart
    for (int i = 2; names.count(c.config.name); ++i) c.config.name = fmt::format("{}_{}", file.stem().string(), i);
    names.insert(c.config.name);
    c.converter = timing.cost_for(c.config);
    in.configs.push_back(std::move(c));
  }
  for (const fs::path& f : trace_paths) in.traces.push_back(gpu_model::load_simulation_trace(f, a.trace_device));
  in.batch_traces = batch_traces(a.batch_traces, root, a.trace_device, in.traces);
  // --emulated: the configurations' own runs, priced with the FP32 traces' per-call times.
  std::vector<gpu_model::EmulatedEstimate> emulated;
  if (!a.emulated.empty()) {
    gpu_model::EmulatedInputs ei;
    ei.runs = gpu_model::load_emulated_runs(a.emulated);
    for (const gpu_model::SimulationTrace& t : in.traces) ei.fp32_measurements.push_back(t.trace);
    ei.measured_on = in.traces.front().measured_on;
    ei.devices = in.devices;
    ei.options = in.options;
    ei.timing = &timing;
    emulated = gpu_model::estimate_emulated(ei);
    progress(fmt::format("simulate: {} emulated runs of {} priced on {} devices", emulated.size() / ei.devices.size(),
                         a.emulated, ei.devices.size()));
  }
  progress(fmt::format("simulate: {} traces, {} configurations, {} devices, {} placement, converter timing {}",
                       in.traces.size(), in.configs.size(), in.devices.size(), a.placement, in.converter_file));

  const gpu_model::SimulationResult result = gpu_model::simulate(std::move(in), progress);
  gpu_model::SimulationReportOptions ro;
  const fs::path out_dir = a.out.empty() ? default_output_dir("simulate") : fs::path(a.out);
  ro.gnuplot = find_gnuplot();
  ro.command = command;
  ro.path_base = root;
  // The folder is written whole or not at all: a killed run leaves the earlier report intact.
  gpu_model::SimulationReportFiles files;
  write_directory_atomically(out_dir, [&](const fs::path& temporary) {
    ro.out_dir = temporary;
    files = gpu_model::write_simulation_report(result, ro);
    if (!emulated.empty()) {
      write_file_atomically(temporary / "emulated.csv", gpu_model::emulated_csv(emulated, root));
      write_file_atomically(temporary / "emulated.json", gpu_model::emulated_json(emulated, command, root));
      write_file_atomically(temporary / "emulated.md", gpu_model::emulated_markdown(emulated, command, root));
      files.written.insert(files.written.end(), {"emulated.csv", "emulated.json", "emulated.md"});
    }
  });
  for (const std::string& note : files.notes) progress("simulate: note: " + note);
  progress(fmt::format("simulate: wrote {} files to {}", files.written.size(), out_dir.string()));
  std::fputs(gpu_model::simulation_summary(result).c_str(), stdout);
  if (!emulated.empty()) {
    fmt::print("\nemulated runs (the configuration's own kernel sequence; work = its FP32 time / FP32's):\n");
    fmt::print("{:<34} {:<22} {:<18} {:>7} {:>9} {:>10} {:>9}\n", "run", "config", "device", "work", "speedup",
               "bytes-only", "measured");
    for (const gpu_model::EmulatedEstimate& e : emulated)
      fmt::print("{:<34} {:<22} {:<18} {:>7.3f} {:>8.3f}x {:>9.3f}x {:>9}\n",
                 e.env + "/" + e.seeds + " " + e.sequence_backend, e.config, e.device, e.work_ratio, e.speedup,
                 e.bytes_only_speedup, e.measured_speedup > 0 ? fmt::format("{:.3f}x", e.measured_speedup) : "-");
  }
}

}  // namespace

void add_simulate_command(CLI::App& app) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "Predict kernel times and speedups of precision configurations from FP32 traces on every device");
  cmd->add_option("--trace", args->traces,
                  "FP32 trace files or folders of *fp32*.trace.json (default: traces/h100/ of the repository)");
  cmd->add_option("--precision", args->precisions,
                  "vapr.precision/1 files or shipped names from configs/precision/ (default: vapr_default)");
  cmd->add_option(
      "--batch-traces", args->batch_traces,
      "FP32 traces (files or folders) of one environment at several IK / TO seed counts, for the batch size "
      "at which each configuration first gains 5% (default: traces/<gpu>_sweep/ and traces/<gpu>_model/sweep/ "
      "with that environment's traces of traces/<gpu>/; 'none' skips the section)");
  cmd->add_option("--device", args->devices, "device profiles: shipped names or YAML files (default: all shipped)");
  cmd->add_option("--trace-device", args->trace_device,
                  "profile of the GPU the traces were measured on (default: from the traces' source.gpu)");
  cmd->add_option(
      "--converter", args->converter,
      "converter timing, vapr.converter-timing/1 (default: reports/sim/converter_timing_catalog_h100_sxm5_80gb.json)");
  cmd->add_option("--placement", args->placement, "where conversion happens: lsu (proposed unit) or sm (instructions)")
      ->check(CLI::IsMember({"lsu", "sm"}));
  add_path_option(cmd, "--out", &args->out, "output folder (default: build/reports/simulate/ of the repository)");
  cmd->add_option("--emulated", args->emulated,
                  "folder of traces of runs planned under configurations, beside the FP32 run of the same problems "
                  "(plan-bench --trace-dir; any backend): price each configuration on its own kernel sequence "
                  "(emulated.{md,json,csv})");
  cmd->add_option("--l2-fraction", args->l2_fraction, "share of L2 that keeps the five tensors, 0..1");
  cmd->add_option("--overlap", args->overlap, "overlap of compute and DRAM time, 0..1");
  cmd->add_option("--launch-us", args->launch_us, "fixed time of one kernel launch, us");
  add_model_term_options(cmd, &args->model_terms);
  cmd->add_option("--sm-scaling", args->sm_scaling,
                  "compute scaling across devices: occupancy (clock and occupied SMs, with issue demands) or linear "
                  "(SMs x clock)")
      ->check(CLI::IsMember({"occupancy", "linear"}));
  cmd->add_option("--issue-demand", args->issue_demand,
                  "per-kernel issue demands, vapr.sm-scaling/1 (default reports/validation/slices/fit.json when "
                  "present; none: 1 for every kernel)");
  cmd->add_flag("--peak-bandwidth", args->peak_bandwidth, "use peak DRAM bandwidth, not the measured copy bandwidth");
  cmd->add_flag("--quiet", args->quiet, "no progress lines on stderr");
  cmd->callback([args] { run_simulate(*args, command_line()); });
}
VAPR_REGISTER_COMMAND(90, add_simulate_command);

}  // namespace vapr::cli
