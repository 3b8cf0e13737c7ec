// `vapr validate-model`: the memory-traffic model against real GPU runs
// (gpu_model/validation.h).
//
//   native paths  every <env>_<seeds>_fp32.trace.json under --traces (default traces/h100 and the
//                 folders of traces/h100_sweep) with its _fp16 / _fp8 siblings: predicted
//                 (FP32 trace + FP16 or E4M3 storage of all five tensors, SM placement, the
//                 converter table's SM instructions) against measured, per call shape, phase
//                 and run;
//   proxy         traces/h100_proxy (bench/traffic_proxy.cu): predicted against measured per
//                 tensor size and width.
// The comparisons and their write-up are gpu_model/validation_report.h's; this file resolves the
// default folders, checks the ones the user named, writes PREFIX.md, PREFIX.json and
// PREFIX_shapes.csv (default reports/validation/model) atomically and prints the summary.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/model_options.h"
#include "cli/options.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/error.h"
#include "vapr/core/provenance.h"
#include "vapr/gpu_model/converter_timing.h"
#include "vapr/gpu_model/launch_fit.h"
#include "vapr/gpu_model/simulation.h"
#include "vapr/gpu_model/validation_report.h"

namespace vapr::cli {
namespace {

namespace fs = std::filesystem;

struct Args {
  std::vector<std::string> traces;
  std::string proxy, ncu, converter, out;
  ModelTermArgs model_terms;
};

}  // namespace

void add_validate_model_command(CLI::App& app) {
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "validate-model",
      "Compare the memory-traffic model's predictions with measured GPU runs: native FP16/FP8 storage traces "
      "and the traffic proxy; writes build/reports/validation/ (or --out)");
  cmd->add_option("--traces", a->traces, "folders of captured traces (default traces/h100 traces/h100_sweep)");
  add_model_term_options(cmd, &a->model_terms);
  cmd->add_option("--proxy", a->proxy, "traffic proxy results (default traces/h100_proxy; 'none' to skip)");
  cmd->add_option(
      "--ncu", a->ncu,
      "ncu CSVs ncu_<fp32|fp16>_*.csv of box_panda at default seeds (default traces/h100_ncu; 'none' to skip)");
  cmd->add_option("--converter", a->converter,
                  "converter timing table (default reports/sim/converter_timing_catalog_h100_sxm5_80gb.json)");
  add_path_option(cmd, "--out", &a->out, "output prefix (default build/reports/validation/model)");
  cmd->callback([a] {
    const fs::path root = repo_root();
    gpu_model::ModelOptions base_options;
    const std::string launch_fit = apply_model_term_options(a->model_terms, root, &base_options);
    std::vector<fs::path> dirs;
    for (const std::string& t : a->traces) dirs.emplace_back(t);
    if (dirs.empty())
      for (const char* d : {"traces/h100", "traces/h100_sweep"})
        if (fs::is_directory(root / d)) dirs.push_back(root / d);
    if (dirs.empty())
      throw ConfigError(fmt::format("no trace folders: {}/traces/h100 does not exist; pass --traces", root.string()));
    const gpu_model::ConverterTiming timing = gpu_model::load_converter_timing(
        a->converter.empty() ? gpu_model::committed_converter_timing(root / "reports") : fs::path(a->converter));
    const fs::path out = a->out.empty() ? default_output_dir("validation") / "model" : fs::path(a->out);

    gpu_model::ValidationInputs in;
    in.trace_dirs = dirs;
    in.timing = &timing;
    in.timing_label = path_for_report(timing.file, root);
    in.base_options = base_options;
    in.launch_fit_label = launch_fit.empty() ? "" : path_for_report(launch_fit, root);
    // A folder the user named must be there; a default one may be missing (the report says so).
    if (a->proxy != "none") {
      in.proxy = {a->proxy.empty() ? root / "traces" / "h100_proxy" : fs::path(a->proxy), !a->proxy.empty()};
      if (in.proxy.required && !fs::exists(in.proxy.dir / "proxy_measured.json"))
        throw ConfigError(fmt::format("--proxy {}: no proxy_measured.json there", a->proxy));
    }
    if (a->ncu != "none") {
      in.ncu = {a->ncu.empty() ? root / "traces" / "h100_ncu" : fs::path(a->ncu), !a->ncu.empty()};
      if (in.ncu.required && !fs::is_directory(in.ncu.dir))
        throw ConfigError(fmt::format("--ncu {}: not a folder", a->ncu));
    }
    in.ncu_fp32_trace = root / "traces" / "h100" / "box_panda_default_fp32.trace.json";
    in.shapes_csv_name = out.filename().string() + "_shapes.csv";
    in.command = command_line();
    in.git_revision = git_revision();
    in.date = utc_timestamp();
    const gpu_model::ValidationReport report = gpu_model::build_validation_report(in);
    const std::string& md = report.markdown;
    write_files_atomically({{out.string() + ".md", md},
                            {out.string() + ".json", report.json.dump(1) + "\n"},
                            {out.string() + "_shapes.csv", report.shapes_csv}});
    std::fputs(md.c_str(), stdout);
  });
}
VAPR_REGISTER_COMMAND(100, add_validate_model_command);

void add_fit_launch_command(CLI::App& app) {
  struct FitArgs {
    std::vector<std::string> traces;
    std::string out;
  };
  auto a = std::make_shared<FitArgs>();
  CLI::App* cmd =
      app.add_subcommand("fit-launch",
                         "Fit each kernel class's fixed time per call on measured FP32 traces at several batch sizes "
                         "(fit.json, fit.md; vapr simulate and validate-model read a committed fit)");
  cmd->add_option("--traces", a->traces, "folders of FP32 traces (default traces/h100 traces/h100_sweep)");
  add_path_option(cmd, "--out", &a->out, "output folder (default: build/reports/validation/launch/)");
  cmd->callback([a] {
    const fs::path root = repo_root();
    std::vector<fs::path> dirs;
    for (const std::string& t : a->traces) dirs.emplace_back(t);
    if (dirs.empty())
      for (const char* d : {"traces/h100", "traces/h100_sweep"})
        if (fs::is_directory(root / d)) dirs.push_back(root / d);
    std::vector<gpu_model::SimulationTrace> traces;
    for (const fs::path& f : gpu_model::fp32_traces(dirs)) {
      traces.push_back(gpu_model::load_simulation_trace(f));
      traces.back().file = path_for_report(f, root);
    }
    const gpu_model::LaunchFit fit = gpu_model::fit_launch_costs(traces, gpu_model::ModelOptions{}.launch_us);
    const fs::path out = a->out.empty() ? default_output_dir("validation") / "launch" : fs::path(a->out);
    fs::create_directories(out);
    write_files_atomically({{out / "fit.json", gpu_model::launch_fit_json(fit, command_line())},
                            {out / "fit.md", gpu_model::launch_fit_markdown(fit, command_line())}});
    fmt::print("{} kernel classes fitted on {} traces, {} used: wrote {}/fit.{{json,md}}\n", fit.kernels.size(),
               fit.traces.size(), fit.launch_us().size(), out.string());
    for (const gpu_model::KernelLaunchFit& k : fit.kernels)
      fmt::print("  {:<24} {:>4} fixed {:8.2f} us  {:8.3f} us/MB  R^2 {:.3f}{}\n", k.kernel, k.used ? "used" : "-",
                 k.fixed_us, k.us_per_mb, k.r2, k.used ? "" : "  (" + k.why + ")");
  });
}
VAPR_REGISTER_COMMAND(110, add_fit_launch_command);

}  // namespace vapr::cli
