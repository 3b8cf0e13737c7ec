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
// Writes PREFIX.md, PREFIX.json and PREFIX_shapes.csv (default reports/validation/model) and
// prints the summary. Aims: speedup errors within 2 points, kernel time errors < 10 %.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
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
#include "vapr/core/format_name.h"
#include "vapr/core/provenance.h"
#include "vapr/gpu_model/converter_timing.h"
#include "vapr/gpu_model/device_profile.h"
#include "vapr/gpu_model/launch_fit.h"
#include "vapr/gpu_model/simulation.h"
#include "vapr/gpu_model/validation.h"

namespace vapr::cli {
namespace {

namespace fs = std::filesystem;

struct Args {
  std::vector<std::string> traces;
  std::string proxy, ncu, converter, out;
  ModelTermArgs model_terms;
};

// FP32 traces (.trace.json or .trace.json.gz), in the given folders (and their subfolders).
std::vector<fs::path> fp32_traces(const std::vector<fs::path>& dirs) {
  std::vector<fs::path> out;
  for (const fs::path& d : dirs) {
    if (!fs::is_directory(d)) throw ConfigError(fmt::format("{}: no such trace folder", d.string()));
    for (const auto& e : fs::recursive_directory_iterator(d)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && (name.ends_with("_fp32.trace.json") || name.ends_with("_fp32.trace.json.gz")))
        out.push_back(e.path());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string pct(double x) { return fmt::format("{:+.1f}%", 100 * x); }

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

    struct Path {
      std::string suffix, label;
      core::PrecisionConfig config;
    };
    const std::vector<Path> paths = {{"fp16", "fp16", core::uniform_precision(core::kFp16, "fp16 storage")},
                                     {"fp8", "fp8 (e4m3)", core::uniform_precision(core::kE4M3Fn, "e4m3 storage")}};
    std::vector<gpu_model::PathComparison> results;
    std::string device_name;
    for (const fs::path& file : fp32_traces(dirs)) {
      const gpu_model::SimulationTrace fp32 = gpu_model::load_simulation_trace(file);
      device_name = fp32.measured_on.name;
      for (const Path& p : paths) {
        std::string narrow_name = file.filename().string();  // <...>_fp32.trace.json[.gz] -> <...>_fp16...
        narrow_name.replace(narrow_name.rfind("_fp32.trace.json") + 1, 4, p.suffix);
        const fs::path narrow_file = file.parent_path() / narrow_name;
        if (!fs::exists(narrow_file)) continue;
        gpu_model::ModelOptions o = base_options;
        o.placement = gpu_model::Placement::kSmInstructions;
        o.converter = timing.cost_for(p.config);
        const gpu_model::TrafficModel model(fp32.measured_on, fp32.measured_on, o);
        const std::string where = file.parent_path().filename().string();
        const std::string label =
            fmt::format("{} {} ik{}/to{} {}", where, fp32.env, fp32.ik_seeds, fp32.to_seeds, p.label);
        std::fprintf(stderr, "validate-model: %s\n", label.c_str());
        results.push_back(
            gpu_model::compare_native_path(fp32.trace, core::read_trace(narrow_file), p.config, model, label));
      }
    }
    if (results.empty()) throw ConfigError("no FP32 trace with an _fp16 or _fp8 sibling in the trace folders");

    std::string md = fmt::format(
        "# The memory-traffic model against measured GPU runs\n\n<!-- {} | {} | git {} -->\n\n"
        "Traces measured on {}; the model calibrates on each FP32 trace and predicts the same run with all five "
        "tensors in FP16 or FP8 (E4M3) storage, converted in SM instructions (converter table {}; memory part bounded "
        "by `{}`; fixed time per call {}). Measured: the "
        "FP16 / FP8 trace of the same problems and seeds. Kernels are compared per call shape; phase and run times "
        "weight each shape by its FP32 call count. Aims: speedup error within 2 points, kernel time error under "
        "10%.\n\n"
        "## Native storage paths\n\n"
        "| run | shapes (unmatched) | kernels within 10% | IK measured / predicted | TO measured / predicted | "
        "run measured / predicted | speedup error | run time error | tensor kernels measured / predicted | "
        "tensor kernels speedup error |\n|---|---|---|---|---|---|---|---|---|---|\n",
        command_line(), utc_timestamp(), git_revision(), device_name, path_for_report(timing.file, root),
        gpu_model::memory_terms_name(base_options.memory_terms),
        launch_fit.empty()
            ? fmt::format("{} us for every kernel", base_options.launch_us)
            : fmt::format("fitted per kernel in `{}` ({} kernels; others {} us)", path_for_report(launch_fit, root),
                          base_options.fixed_us_by_kernel.size(), base_options.launch_us));
    nlohmann::ordered_json j;
    j["schema"] = "vapr.model-validation/1";
    j["command"] = command_line();
    j["git_revision"] = git_revision();
    j["date"] = utc_timestamp();
    j["memory_terms"] = gpu_model::memory_terms_name(base_options.memory_terms);
    j["launch_fit"] = launch_fit.empty() ? "" : path_for_report(launch_fit, root);
    j["device"] = device_name;
    std::string csv =
        "run,phase,kernel,grid,elements,fp32_calls,fp32_us,measured_us,predicted_us,measured_speedup,"
        "predicted_speedup,time_error\n";
    double sum_abs_pp = 0, max_abs_pp = 0, sum_abs_tensor_pp = 0, max_abs_tensor_pp = 0;
    size_t shapes = 0, within = 0;
    // The trivial predictor beside the model: "no change" (every speedup 1.00, every narrow
    // kernel as fast as its FP32 call). A model that does not beat it shows nothing.
    double none_sum_pp = 0, none_max_pp = 0, none_sum_tensor_pp = 0, none_max_tensor_pp = 0;
    size_t none_within = 0;
    // The second baseline, on the tensor kernels: their speedup is the FP32 / narrow byte ratio.
    double bytes_sum_tensor_pp = 0, bytes_max_tensor_pp = 0;
    for (const gpu_model::PathComparison& r : results) {
      const auto& ik = r.phases[static_cast<int>(core::Phase::kIk)];
      const auto& to = r.phases[static_cast<int>(core::Phase::kTrajopt)];
      const gpu_model::TimeTotals& tk = r.tensor_kernels;
      md += fmt::format(
          "| {} | {} ({}) | {} | {:.3f} / {:.3f} | {:.3f} / {:.3f} | {:.3f} / {:.3f} | {:+.1f} pp | {} | {:.3f} / "
          "{:.3f} | "
          "{:+.1f} pp |\n",
          r.label, r.shapes.size(), r.unmatched_shapes, r.kernels_within_10pct, ik.measured_speedup(),
          ik.predicted_speedup(), to.measured_speedup(), to.predicted_speedup(), r.total.measured_speedup(),
          r.total.predicted_speedup(), r.total.speedup_error_pp(), pct(r.total.time_error()), tk.measured_speedup(),
          tk.predicted_speedup(), tk.speedup_error_pp());
      sum_abs_pp += std::abs(r.total.speedup_error_pp());
      max_abs_pp = std::max(max_abs_pp, std::abs(r.total.speedup_error_pp()));
      sum_abs_tensor_pp += std::abs(tk.speedup_error_pp());
      max_abs_tensor_pp = std::max(max_abs_tensor_pp, std::abs(tk.speedup_error_pp()));
      shapes += r.shapes.size();
      within += r.kernels_within_10pct;
      const double none_pp = 100.0 * (1.0 - r.total.measured_speedup());
      const double none_tensor_pp = 100.0 * (1.0 - tk.measured_speedup());
      none_sum_pp += std::abs(none_pp);
      none_max_pp = std::max(none_max_pp, std::abs(none_pp));
      none_sum_tensor_pp += std::abs(none_tensor_pp);
      none_max_tensor_pp = std::max(none_max_tensor_pp, std::abs(none_tensor_pp));
      for (const gpu_model::ShapeComparison& s : r.shapes)
        if (s.measured_us > 0 && std::abs(s.fp32_us / s.measured_us - 1.0) < 0.10) ++none_within;
      bytes_sum_tensor_pp += std::abs(r.byte_ratio_error_pp());
      bytes_max_tensor_pp = std::max(bytes_max_tensor_pp, std::abs(r.byte_ratio_error_pp()));
      nlohmann::ordered_json jr = {{"run", r.label},
                                   {"storage", r.storage},
                                   {"unmatched_shapes", r.unmatched_shapes},
                                   {"kernels_within_10pct", r.kernels_within_10pct},
                                   {"measured_speedup", r.total.measured_speedup()},
                                   {"predicted_speedup", r.total.predicted_speedup()},
                                   {"speedup_error_pp", r.total.speedup_error_pp()},
                                   {"time_error", r.total.time_error()},
                                   {"tensor_kernels",
                                    {{"measured_speedup", tk.measured_speedup()},
                                     {"predicted_speedup", tk.predicted_speedup()},
                                     {"speedup_error_pp", tk.speedup_error_pp()},
                                     {"byte_ratio_speedup", r.byte_ratio_speedup()},
                                     {"byte_ratio_error_pp", r.byte_ratio_error_pp()}}}};
      for (size_t p = 0; p < core::kPhaseNames.size(); ++p)
        if (r.phases[p].fp32_us > 0)
          jr["phases"][std::string(core::kPhaseNames[p])] = {{"measured_speedup", r.phases[p].measured_speedup()},
                                                             {"predicted_speedup", r.phases[p].predicted_speedup()},
                                                             {"speedup_error_pp", r.phases[p].speedup_error_pp()}};
      for (const gpu_model::ShapeComparison& s : r.shapes)
        csv += fmt::format("\"{}\",{},{},{},{},{},{:.3f},{:.3f},{:.3f},{:.4f},{:.4f},{:.4f}\n", r.label,
                           core::kPhaseNames[static_cast<int>(s.phase)], s.kernel, s.grid, s.elements, s.fp32_calls,
                           s.fp32_us, s.measured_us, s.predicted_us, s.measured_speedup(), s.predicted_speedup(),
                           s.time_error());
      j["native_paths"].push_back(jr);
    }
    const double mean_pp = sum_abs_pp / static_cast<double>(results.size());
    const double mean_tensor_pp = sum_abs_tensor_pp / static_cast<double>(results.size());
    md += fmt::format(
        "\nOver {} runs: mean |speedup error| {:.1f} pp, largest {:.1f} pp (tensor kernels only: mean {:.1f} "
        "pp, largest {:.1f} pp); {} of {} call shapes ({:.0f}%) have a kernel time error under 10%. "
        "Per-shape figures: `{}`.\n",
        results.size(), mean_pp, max_abs_pp, mean_tensor_pp, max_abs_tensor_pp, within, shapes,
        shapes ? 100.0 * static_cast<double>(within) / static_cast<double>(shapes) : 0.0,
        out.filename().string() + "_shapes.csv");
    const double n_runs = static_cast<double>(results.size());
    md += fmt::format(
        "The no-change predictor on the same runs: mean {:.1f} pp, largest {:.1f} pp (tensor kernels: mean "
        "{:.1f} pp, largest {:.1f} pp); {} of {} call shapes within 10%.\n",
        none_sum_pp / n_runs, none_max_pp, none_sum_tensor_pp / n_runs, none_max_tensor_pp, none_within, shapes);
    md += fmt::format(
        "The byte-ratio predictor (tensor kernels sped up by FP32 bytes / narrow bytes) on the tensor "
        "kernels: mean {:.1f} pp, largest {:.1f} pp.\n",
        bytes_sum_tensor_pp / n_runs, bytes_max_tensor_pp);
    j["summary"] = {{"runs", results.size()},
                    {"mean_abs_speedup_error_pp", mean_pp},
                    {"mean_abs_tensor_kernel_speedup_error_pp", mean_tensor_pp},
                    {"max_abs_tensor_kernel_speedup_error_pp", max_abs_tensor_pp},
                    {"max_abs_speedup_error_pp", max_abs_pp},
                    {"shapes", shapes},
                    {"shapes_within_10pct", within},
                    {"no_change",
                     {{"mean_abs_speedup_error_pp", none_sum_pp / n_runs},
                      {"max_abs_speedup_error_pp", none_max_pp},
                      {"mean_abs_tensor_kernel_speedup_error_pp", none_sum_tensor_pp / n_runs},
                      {"max_abs_tensor_kernel_speedup_error_pp", none_max_tensor_pp},
                      {"shapes_within_10pct", none_within}}},
                    {"byte_ratio",
                     {{"mean_abs_tensor_kernel_speedup_error_pp", bytes_sum_tensor_pp / n_runs},
                      {"max_abs_tensor_kernel_speedup_error_pp", bytes_max_tensor_pp}}}};

    // A folder the user named must be there; the defaults may be missing (a checkout without
    // those measurements), and the report says that the section was skipped.
    const fs::path proxy_dir = a->proxy.empty() ? root / "traces" / "h100_proxy" : fs::path(a->proxy);
    if (!a->proxy.empty() && a->proxy != "none" && !fs::exists(proxy_dir / "proxy_measured.json"))
      throw ConfigError(fmt::format("--proxy {}: no proxy_measured.json there", a->proxy));
    if (a->proxy.empty() && !fs::exists(proxy_dir / "proxy_measured.json"))
      md += fmt::format("\n## Traffic proxy\n\nSkipped: {} does not exist.\n",
                        (proxy_dir / "proxy_measured.json").string());
    if (a->proxy != "none" && fs::exists(proxy_dir / "proxy_measured.json")) {
      const gpu_model::ProxyValidation pv = gpu_model::compare_proxy(proxy_dir, base_options);
      const std::vector<gpu_model::ProxyComparison>& proxy = pv.runs;
      md += fmt::format(
          "\n## Traffic proxy ({}, {} SMs{}; SM placement, {:.0f} thread instructions a value)\n\n"
          "Beside the model stand two baselines: no change (speedup 1.00) and the byte ratio (FP32 "
          "bytes over packed bytes).\n\n"
          "| values | width | FP32 us | measured us | predicted us | measured speedup | predicted speedup | "
          "error | no-change error | byte-ratio error |\n|---|---|---|---|---|---|---|---|---|---|\n",
          pv.device, pv.sms,
          pv.mps_active_thread_percentage.empty() ? ""
                                                  : ", MPS active threads " + pv.mps_active_thread_percentage + "%",
          pv.instructions_per_value);
      // Mean and worst |error| of each predictor, over all points and over the points where
      // the measured speedup moved by 5% or more (where a predictor has something to get right).
      struct Score {
        double sum = 0, worst = 0;
        int n = 0;
        void add(double e) { sum += std::abs(e), worst = std::max(worst, std::abs(e)), ++n; }
        std::string text() const { return n ? fmt::format("{:.1f} / {:.1f} pp", sum / n, worst) : "-"; }
      };
      Score model_all, none_all, bytes_all, model_moved, none_moved, bytes_moved;
      for (const gpu_model::ProxyComparison& c : proxy) {
        md += fmt::format(
            "| {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.3f} | {:.3f} | {:+.1f} pp | {:+.1f} pp | {:+.1f} pp |\n",
            c.values, c.width, c.fp32_us, c.measured_us, c.predicted_us, c.measured_speedup(), c.predicted_speedup(),
            c.speedup_error_pp(), c.no_change_error_pp(), c.byte_ratio_error_pp());
        model_all.add(c.speedup_error_pp());
        none_all.add(c.no_change_error_pp());
        bytes_all.add(c.byte_ratio_error_pp());
        if (std::abs(c.measured_speedup() - 1.0) >= 0.05) {
          model_moved.add(c.speedup_error_pp());
          none_moved.add(c.no_change_error_pp());
          bytes_moved.add(c.byte_ratio_error_pp());
        }
        j["proxy"].push_back({{"values", c.values},
                              {"width", c.width},
                              {"fp32_us", c.fp32_us},
                              {"measured_us", c.measured_us},
                              {"predicted_us", c.predicted_us},
                              {"measured_speedup", c.measured_speedup()},
                              {"predicted_speedup", c.predicted_speedup()},
                              {"speedup_error_pp", c.speedup_error_pp()},
                              {"no_change_error_pp", c.no_change_error_pp()},
                              {"byte_ratio_error_pp", c.byte_ratio_error_pp()}});
      }
      if (!proxy.empty()) {
        md +=
            fmt::format("\nMean / worst |speedup error| over {} proxy points: model {}, no change {}, byte ratio {}.\n",
                        proxy.size(), model_all.text(), none_all.text(), bytes_all.text());
        md += fmt::format(
            "Over the {} points whose measured speedup moved by 5% or more: model {}, no change {}, "
            "byte ratio {}.\n",
            model_moved.n, model_moved.text(), none_moved.text(), bytes_moved.text());
        j["proxy_summary"] = {
            {"device", pv.device},
            {"sms", pv.sms},
            {"points", proxy.size()},
            {"moved_points", model_moved.n},
            {"mean_abs_error_pp",
             {{"model", model_all.sum / model_all.n},
              {"no_change", none_all.sum / none_all.n},
              {"byte_ratio", bytes_all.sum / bytes_all.n}}},
            {"worst_abs_error_pp",
             {{"model", model_all.worst}, {"no_change", none_all.worst}, {"byte_ratio", bytes_all.worst}}}};
      }
    }
    const fs::path ncu_dir = a->ncu.empty() ? root / "traces" / "h100_ncu" : fs::path(a->ncu);
    if (!a->ncu.empty() && a->ncu != "none" && !fs::is_directory(ncu_dir))
      throw ConfigError(fmt::format("--ncu {}: not a folder", a->ncu));
    if (a->ncu.empty() && !fs::is_directory(ncu_dir))
      md += fmt::format("\n## DRAM bytes: model against Nsight Compute\n\nSkipped: {} does not exist.\n",
                        ncu_dir.string());
    if (a->ncu != "none" && fs::is_directory(ncu_dir)) {
      md +=
          "\n## DRAM bytes: model against Nsight Compute\n\n"
          "ncu sampled the first 400 kernel launches from launch 0 and from launch 1150 of one box_panda problem\n"
          "(default seeds), with L2 not flushed between kernels (`--cache-control none`). The model's DRAM bytes\n"
          "per launch come from the same shapes in `box_panda_default_fp32`'s trace (FP32 or FP16 storage).\n"
          "The L2 hit rate is `lts__t_sector_hit_rate.pct` as ncu reports it. At these batch sizes every tensor\n"
          "stays in L2 (the model agrees: 0 tensor bytes from DRAM); the model's assumption that the other\n"
          "buffers (joint angles, frames, costs) always go to DRAM over-estimates their DRAM bytes.\n\n"
          "| file | kernel | grid | launches | ncu DRAM bytes | ncu L2 hit | model DRAM bytes | model / ncu |\n"
          "|---|---|---|---|---|---|---|---|\n";
      std::vector<fs::path> files;
      for (const auto& e : fs::directory_iterator(ncu_dir))
        if (e.path().extension() == ".csv") files.push_back(e.path());
      std::sort(files.begin(), files.end());
      const fs::path fp32_file = root / "traces" / "h100" / "box_panda_default_fp32.trace.json";
      if (!files.empty() && !fs::exists(fp32_file))
        throw ConfigError(fmt::format("{}: needed for the ncu comparison", fp32_file.string()));
      const gpu_model::SimulationTrace fp32 =
          files.empty() ? gpu_model::SimulationTrace{} : gpu_model::load_simulation_trace(fp32_file);
      for (const fs::path& f : files) {
        const std::string name = f.filename().string();
        const bool fp16 = name.find("fp16") != std::string::npos;
        gpu_model::ModelOptions o = base_options;
        o.placement = gpu_model::Placement::kSmInstructions;
        const core::PrecisionConfig config =
            fp16 ? core::uniform_precision(core::kFp16, "fp16 storage") : core::PrecisionConfig{};
        o.converter = timing.cost_for(config);
        const gpu_model::TrafficModel model(fp32.measured_on, fp32.measured_on, o);
        for (const gpu_model::DramComparison& c :
             gpu_model::compare_dram_bytes(fp32.trace, model, config, gpu_model::read_ncu_csv(f))) {
          md += fmt::format("| {} | {} | {} | {} | {:.0f} | {:.1f}% | {:.0f} | {:.2f} |\n", name, c.measured.kernel,
                            c.measured.grid, c.measured.launches, c.measured.dram_bytes, c.measured.l2_hit_pct,
                            c.predicted_bytes, c.ratio());
          j["ncu"].push_back({{"file", name},
                              {"kernel", c.measured.kernel},
                              {"grid", c.measured.grid},
                              {"launches", c.measured.launches},
                              {"ncu_dram_bytes", c.measured.dram_bytes},
                              {"ncu_l2_hit_pct", c.measured.l2_hit_pct},
                              {"ncu_time_us", c.measured.time_us},
                              {"model_dram_bytes", c.predicted_bytes}});
        }
      }
    }
    write_files_atomically(
        {{out.string() + ".md", md}, {out.string() + ".json", j.dump(1) + "\n"}, {out.string() + "_shapes.csv", csv}});
    std::fputs(md.c_str(), stdout);
  });
}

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
    for (const fs::path& f : fp32_traces(dirs)) {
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

}  // namespace vapr::cli
