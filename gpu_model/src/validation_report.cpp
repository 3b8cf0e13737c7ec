// The validate-model report; see validation_report.h.
#include "vapr/gpu_model/validation_report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "vapr/core/error.h"
#include "vapr/core/precision_config.h"
#include "vapr/gpu_model/device_profile.h"
#include "vapr/gpu_model/simulation.h"
#include "vapr/gpu_model/validation.h"

namespace vapr::gpu_model {
namespace {

namespace fs = std::filesystem;

std::string pct(double x) { return fmt::format("{:+.1f}%", 100 * x); }

// Runs the model on every FP32 trace's FP16 / FP8 sibling (SM placement, the converter table's
// instructions) and compares it with the measured sibling.
std::vector<PathComparison> compare_native_paths(const ValidationInputs& in, std::string& device_name) {
  const ModelOptions& base_options = in.base_options;
  struct Path {
    std::string suffix, label;
    core::PrecisionConfig config;
  };
  const std::vector<Path> paths = {{"fp16", "fp16", core::uniform_precision(core::kFp16, "fp16 storage")},
                                   {"fp8", "fp8 (e4m3)", core::uniform_precision(core::kE4M3Fn, "e4m3 storage")}};
  std::vector<PathComparison> results;
  for (const fs::path& file : fp32_traces(in.trace_dirs)) {
    const SimulationTrace fp32 = load_simulation_trace(file);
    device_name = fp32.measured_on.name;
    for (const Path& p : paths) {
      std::string narrow_name = file.filename().string();  // <...>_fp32.trace.json[.gz] -> <...>_fp16...
      narrow_name.replace(narrow_name.rfind("_fp32.trace.json") + 1, 4, p.suffix);
      const fs::path narrow_file = file.parent_path() / narrow_name;
      if (!fs::exists(narrow_file)) continue;
      ModelOptions o = base_options;
      o.placement = Placement::kSmInstructions;
      o.converter = in.timing->cost_for(p.config);
      const TrafficModel model(fp32.measured_on, fp32.measured_on, o);
      const std::string where = file.parent_path().filename().string();
      const std::string label =
          fmt::format("{} {} ik{}/to{} {}", where, fp32.env, fp32.ik_seeds, fp32.to_seeds, p.label);
      std::fprintf(stderr, "validate-model: %s\n", label.c_str());
      results.push_back(compare_native_path(fp32.trace, core::read_trace(narrow_file), p.config, model, label));
    }
  }
  if (results.empty()) throw ConfigError("no FP32 trace with an _fp16 or _fp8 sibling in the trace folders");
  return results;
}

// The native paths' table and summary, beside the no-change and byte-ratio predictors.
void write_native_section(const ValidationInputs& in, const std::vector<PathComparison>& results,
                          const std::string& device_name, ValidationReport& report) {
  const ModelOptions& base_options = in.base_options;
  std::string& md = report.markdown;
  md = fmt::format(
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
      in.command, in.date, in.git_revision, device_name, in.timing_label, memory_terms_name(base_options.memory_terms),
      in.launch_fit_label.empty()
          ? fmt::format("{} us for every kernel", base_options.launch_us)
          : fmt::format("fitted per kernel in `{}` ({} kernels; others {} us)", in.launch_fit_label,
                        base_options.fixed_us_by_kernel.size(), base_options.launch_us));
  nlohmann::ordered_json& j = report.json;
  j["schema"] = "vapr.model-validation/1";
  j["command"] = in.command;
  j["git_revision"] = in.git_revision;
  j["date"] = in.date;
  j["memory_terms"] = memory_terms_name(base_options.memory_terms);
  j["launch_fit"] = in.launch_fit_label;
  j["device"] = device_name;
  std::string& csv = report.shapes_csv;
  csv =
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
  for (const PathComparison& r : results) {
    const auto& ik = r.phases[static_cast<int>(core::Phase::kIk)];
    const auto& to = r.phases[static_cast<int>(core::Phase::kTrajopt)];
    const TimeTotals& tk = r.tensor_kernels;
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
    for (const ShapeComparison& s : r.shapes)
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
    for (const ShapeComparison& s : r.shapes)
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
      shapes ? 100.0 * static_cast<double>(within) / static_cast<double>(shapes) : 0.0, in.shapes_csv_name);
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
}

// The traffic proxy's table, beside the no-change and byte-ratio predictors.
void write_proxy_section(const ValidationInputs& in, ValidationReport& r) {
  std::string& md = r.markdown;
  nlohmann::ordered_json& j = r.json;
  const ModelOptions& base_options = in.base_options;
  // A default folder may be missing (a checkout without those measurements): the report says
  // that the section was skipped.
  const fs::path& proxy_dir = in.proxy.dir;
  if (proxy_dir.empty()) return;
  if (!in.proxy.required && !fs::exists(proxy_dir / "proxy_measured.json"))
    md += fmt::format("\n## Traffic proxy\n\nSkipped: {} does not exist.\n",
                      (proxy_dir / "proxy_measured.json").string());
  if (fs::exists(proxy_dir / "proxy_measured.json")) {
    const ProxyValidation pv = compare_proxy(proxy_dir, base_options);
    const std::vector<ProxyComparison>& proxy = pv.runs;
    md += fmt::format(
        "\n## Traffic proxy ({}, {} SMs{}; SM placement, {:.0f} thread instructions a value)\n\n"
        "Beside the model stand two baselines: no change (speedup 1.00) and the byte ratio (FP32 "
        "bytes over packed bytes).\n\n"
        "| values | width | FP32 us | measured us | predicted us | measured speedup | predicted speedup | "
        "error | no-change error | byte-ratio error |\n|---|---|---|---|---|---|---|---|---|---|\n",
        pv.device, pv.sms,
        pv.mps_active_thread_percentage.empty() ? "" : ", MPS active threads " + pv.mps_active_thread_percentage + "%",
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
    for (const ProxyComparison& c : proxy) {
      md += fmt::format(
          "| {} | {} | {:.2f} | {:.2f} | {:.2f} | {:.3f} | {:.3f} | {:+.1f} pp | {:+.1f} pp | {:+.1f} pp |\n", c.values,
          c.width, c.fp32_us, c.measured_us, c.predicted_us, c.measured_speedup(), c.predicted_speedup(),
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
      md += fmt::format("\nMean / worst |speedup error| over {} proxy points: model {}, no change {}, byte ratio {}.\n",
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
}

// The model's DRAM bytes per launch against Nsight Compute's.
void write_ncu_section(const ValidationInputs& in, ValidationReport& r) {
  std::string& md = r.markdown;
  nlohmann::ordered_json& j = r.json;
  const ModelOptions& base_options = in.base_options;
  const fs::path& ncu_dir = in.ncu.dir;
  if (ncu_dir.empty()) return;
  if (!in.ncu.required && !fs::is_directory(ncu_dir))
    md +=
        fmt::format("\n## DRAM bytes: model against Nsight Compute\n\nSkipped: {} does not exist.\n", ncu_dir.string());
  if (fs::is_directory(ncu_dir)) {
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
    const fs::path& fp32_file = in.ncu_fp32_trace;
    if (!files.empty() && !fs::exists(fp32_file))
      throw ConfigError(fmt::format("{}: needed for the ncu comparison", fp32_file.string()));
    const SimulationTrace fp32 = files.empty() ? SimulationTrace{} : load_simulation_trace(fp32_file);
    for (const fs::path& f : files) {
      const std::string name = f.filename().string();
      const bool fp16 = name.find("fp16") != std::string::npos;
      ModelOptions o = base_options;
      o.placement = Placement::kSmInstructions;
      const core::PrecisionConfig config =
          fp16 ? core::uniform_precision(core::kFp16, "fp16 storage") : core::PrecisionConfig{};
      o.converter = in.timing->cost_for(config);
      const TrafficModel model(fp32.measured_on, fp32.measured_on, o);
      for (const DramComparison& c : compare_dram_bytes(fp32.trace, model, config, read_ncu_csv(f))) {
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
}

}  // namespace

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

ValidationReport build_validation_report(const ValidationInputs& in) {
  ValidationReport r;
  std::string device_name;
  const std::vector<PathComparison> results = compare_native_paths(in, device_name);
  write_native_section(in, results, device_name, r);
  write_proxy_section(in, r);
  write_ncu_section(in, r);
  return r;
}

}  // namespace vapr::gpu_model
