// `vapr validate-slices DIR`: fit the traffic model's SM scaling on CUDA MPS slices of one GPU
// and validate it on held-out SM counts and environments (gpu_model/sm_scaling.h). Writes
// slices.md, points.csv and fit.json (the issue demands `vapr simulate` reads) into one folder,
// whole or not at all, and prints the report.
//
// The split's defaults are fixed here, before any slice trace was measured: the 66- and
// 14-SM slices (CUDA MPS at 50 % and 12 %, the stand-ins for the RTX 2080 Ti's 68 SMs and
// Orin's 16) and bookshelf_small_panda are held out.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/options.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/error.h"
#include "vapr/gpu_model/converter_timing.h"
#include "vapr/gpu_model/device_profile.h"
#include "vapr/gpu_model/simulation.h"
#include "vapr/gpu_model/sm_scaling.h"

namespace vapr::cli {
namespace {

namespace fs = std::filesystem;

struct SliceArgs {
  std::string dir, device, converter, out;
  std::vector<int> test_sms = {66, 14};
  std::vector<std::string> test_envs = {"bookshelf_small_panda"};
};

/// The profile of the whole GPU the slices were cut from: the one every trace names in
/// /source/gpu (a default profile would mislabel another GPU's slices).
std::string traced_device(const std::vector<gpu_model::SliceRun>& runs) {
  std::string device;
  for (const gpu_model::SliceRun& r : runs) {
    const std::string gpu = r.trace.source_text("gpu");
    const std::string name = gpu_model::infer_trace_device(gpu, r.file);
    if (name.empty())
      throw ConfigError(
          fmt::format("{}: /source/gpu '{}' names no shipped device profile; give --device", r.file, gpu));
    if (!device.empty() && name != device)
      throw ConfigError(fmt::format("{}: measured on {}, earlier slices on {}; give --device", r.file, name, device));
    device = name;
  }
  return device;
}

}  // namespace

void add_validate_slices_command(CLI::App& app) {
  auto a = std::make_shared<SliceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "validate-slices",
      "Fit the model's SM scaling on CUDA MPS slices of a GPU and validate it on held-out SM counts and "
      "environments; writes slices.md, points.csv, fit.json (default build/reports/validation/slices/)");
  cmd->add_option("dir", a->dir, "folder of mps<P>/trial<k>/*.trace.json[.gz] (scripts/gpu/run_model_measurements.sh)")
      ->required();
  cmd->add_option("--device", a->device,
                  "profile of the whole GPU the slices are cut from (default: the one the traces name)");
  cmd->add_option("--test-sms", a->test_sms, "SM counts held out of the fit (default 66 14)");
  cmd->add_option("--test-env", a->test_envs, "environments held out of the fit (default bookshelf_small_panda)");
  cmd->add_option("--converter", a->converter,
                  "converter timing table (default reports/sim/converter_timing_catalog_h100_sxm5_80gb.json)");
  add_path_option(cmd, "--out", &a->out, "output folder (default build/reports/validation/slices/)");
  cmd->callback([a] {
    const fs::path root = repo_root();
    const std::vector<gpu_model::SliceRun> runs = gpu_model::load_slice_runs(a->dir);
    const gpu_model::ConverterTiming timing = gpu_model::load_converter_timing(
        a->converter.empty() ? gpu_model::committed_converter_timing(root / "reports") : fs::path(a->converter));
    gpu_model::SliceSplit split;
    split.test_sms.insert(a->test_sms.begin(), a->test_sms.end());
    split.test_envs.insert(a->test_envs.begin(), a->test_envs.end());
    fmt::print(stderr, "validate-slices: {} traces from {}\n", runs.size(), a->dir);
    const gpu_model::SliceValidation v = gpu_model::validate_slices(
        runs, gpu_model::find_device_profile(a->device.empty() ? traced_device(runs) : a->device), split, {}, timing);
    const std::string command = command_line();
    const fs::path out = a->out.empty() ? default_output_dir("validation/slices") : fs::path(a->out);
    const std::string report = gpu_model::slice_report_markdown(v, command);
    write_directory_atomically(out, [&](const fs::path& tmp) {
      write_file_atomically(tmp / "slices.md", report);
      write_file_atomically(tmp / "points.csv", gpu_model::slice_points_csv(v));
      write_file_atomically(tmp / "fit.json", gpu_model::slice_fit_json(v, command));
    });
    std::fputs(report.c_str(), stdout);
    fmt::print(stderr, "validate-slices: wrote {}\n", out.string());
  });
}
VAPR_REGISTER_COMMAND(120, add_validate_slices_command);

}  // namespace vapr::cli
