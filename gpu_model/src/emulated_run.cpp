// Pricing a configuration's own kernel sequence with FP32 per-call times (emulated_run.h).
#include "vapr/gpu_model/emulated_run.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <tuple>
#include <vector>

#include "vapr/core/error.h"
#include "vapr/core/catalog.h"
#include "vapr/core/provenance.h"
#include "vapr/gpu_model/simulation.h"

namespace vapr::gpu_model {
namespace {

using core::KernelInvocation;

// What makes two calls the same work (core::WorkStep's fields, without the attempt).
using WorkKey = std::tuple<int, std::string, std::vector<std::tuple<int, int, uint64_t>>, uint64_t, uint64_t>;

WorkKey work_key(const KernelInvocation& k) {
  std::vector<std::tuple<int, int, uint64_t>> tensors;
  for (const core::TensorAccess& t : k.tensors)
    tensors.emplace_back(static_cast<int>(t.tensor), static_cast<int>(t.access), t.elements);
  return {static_cast<int>(k.phase), k.kernel, tensors, k.other_read_bytes, k.other_write_bytes};
}

double call_size(const KernelInvocation& k) {
  double size = static_cast<double>(k.other_read_bytes + k.other_write_bytes);
  for (const core::TensorAccess& t : k.tensors) size += static_cast<double>(t.elements);
  return size;
}

struct Mean {
  double total_us = 0;
  double calls = 0;
  double per_call() const { return total_us / calls; }
};

// Per-call time against call size for one kernel, from every size the FP32 run measured.
class SizeCurve {
 public:
  void add(double size, double us, double calls) {
    Mean& m = points_[size];
    m.total_us += us * calls;
    m.calls += calls;
  }
  double at(double size) const {
    auto hi = points_.lower_bound(size);
    if (hi == points_.begin()) return hi->second.per_call();  // below the range: the smallest measured
    if (hi == points_.end()) {                                // above it: in proportion to size
      const auto& [top, m] = *points_.rbegin();
      return top > 0 ? m.per_call() * size / top : m.per_call();
    }
    auto lo = std::prev(hi);
    const double f = (size - lo->first) / (hi->first - lo->first);
    return lo->second.per_call() + f * (hi->second.per_call() - lo->second.per_call());
  }

 private:
  std::map<double, Mean> points_;
};

// Per-call time against the L-BFGS pairs held, for one work key of lbfgs_direction: a least
// squares line over the measured calls (weighted by their count), read inside the measured range
// of pairs (clamped at its ends). Fitted only where the measurement held at least two different
// pair counts.
class PairsLine {
 public:
  void add(double pairs, double us, double calls) {
    w_ += calls;
    p_ += calls * pairs;
    t_ += calls * us;
    pp_ += calls * pairs * pairs;
    pt_ += calls * pairs * us;
    lo_ = std::min(lo_, pairs);
    hi_ = std::max(hi_, pairs);
  }
  bool fitted() const { return w_ > 0 && hi_ - lo_ > 1e-9 && variance() > 0; }
  double at(double pairs) const {
    const double p = std::clamp(pairs, lo_, hi_);
    const double slope = (pt_ / w_ - (p_ / w_) * (t_ / w_)) / variance();
    return std::max(0.0, t_ / w_ + slope * (p - p_ / w_));
  }

 private:
  double variance() const { return pp_ / w_ - (p_ / w_) * (p_ / w_); }
  double w_ = 0, p_ = 0, t_ = 0, pp_ = 0, pt_ = 0;
  double lo_ = 1e300, hi_ = -1e300;
};

}  // namespace

PricedSequence price_sequence(const core::Trace& fp32_measured, const core::Trace& sequence) {
  const std::string storage = fp32_measured.source_field("storage");
  if (!storage.empty() && storage != "fp32")
    throw TraceError(fmt::format("pricing needs an FP32 measurement; this trace's storage is '{}'", storage));
  std::map<WorkKey, Mean> exact;
  std::map<std::pair<int, std::string>, SizeCurve> by_phase;
  std::map<std::string, SizeCurve> by_kernel;  // a phase the FP32 run never entered (e.g. geometric)
  std::map<WorkKey, PairsLine> by_pairs;       // lbfgs_direction calls that recorded their pairs
  for (const KernelInvocation& k : fp32_measured.invocations) {
    if (!(k.time_us >= 0)) throw TraceError(fmt::format("FP32 measurement: {} has no valid time", k.kernel));
    const double n = static_cast<double>(k.count());
    const WorkKey key = work_key(k);
    Mean& m = exact[key];
    m.total_us += k.time_us * n;
    m.calls += n;
    if (k.lbfgs_pairs) by_pairs[key].add(*k.lbfgs_pairs, k.time_us, n);
    by_phase[{static_cast<int>(k.phase), k.kernel}].add(call_size(k), k.time_us, n);
    by_kernel[k.kernel].add(call_size(k), k.time_us, n);
  }
  PricedSequence out;
  out.trace = sequence;
  nlohmann::json source = nlohmann::json::parse(sequence.source_json);
  source["priced_from"] = source.value("storage", "");
  source["storage"] = "fp32";
  out.trace.source_json = source.dump();
  for (KernelInvocation& k : out.trace.invocations) {
    for (core::TensorAccess& t : k.tensors) t.bytes = t.elements * 4;  // the FP32 run of this work
    const uint64_t n = k.count();
    out.calls += n;
    k.time_us_min.reset();
    k.time_us_max.reset();
    k.start_us.reset();
    const WorkKey key = work_key(k);
    if (const auto it = exact.find(key); it != exact.end()) {
      const auto line = k.lbfgs_pairs ? by_pairs.find(key) : by_pairs.end();
      if (line != by_pairs.end() && line->second.fitted()) {
        k.time_us = line->second.at(*k.lbfgs_pairs);
        out.pairs_priced_calls += n;
      } else {
        k.time_us = it->second.per_call();
      }
      out.exact_calls += n;
      continue;
    }
    const auto phase_curve = by_phase.find({static_cast<int>(k.phase), k.kernel});
    const auto kernel_curve = by_kernel.find(k.kernel);
    if (kernel_curve == by_kernel.end())
      throw TraceError(fmt::format("the sequence calls {} ({}), which the FP32 measurement never ran", k.kernel,
                                   core::kPhaseNames[static_cast<int>(k.phase)]));
    k.time_us = (phase_curve != by_phase.end() ? phase_curve->second : kernel_curve->second).at(call_size(k));
    out.interpolated_calls += n;
  }
  return out;
}

namespace {

double kernel_time(const core::Trace& t) {
  double us = 0;
  for (const KernelInvocation& k : t.invocations) us += k.time_us * static_cast<double>(k.count());
  return us;
}

uint64_t kernel_calls(const core::Trace& t, const std::string& kernel) {
  uint64_t calls = 0;
  for (const KernelInvocation& k : t.invocations) calls += k.kernel == kernel ? k.count() : 0;
  return calls;
}

double kernel_us(const Prediction& p, const std::string& kernel, bool fp32) {
  double us = 0;
  for (const KernelPrediction& k : p.kernels) us += k.kernel == kernel ? (fp32 ? k.fp32_us : k.predicted_us) : 0.0;
  return us;
}

// The curvature pairs lbfgs_direction held per seed, averaged over its calls; -1 when the
// trace records none.
double mean_lbfgs_pairs(const core::Trace& t) {
  double total = 0, calls = 0;
  for (const KernelInvocation& k : t.invocations)
    if (k.lbfgs_pairs) {
      total += *k.lbfgs_pairs * static_cast<double>(k.count());
      calls += static_cast<double>(k.count());
    }
  return calls > 0 ? total / calls : -1.0;
}

bool same_problems(const EmulatedRun& a, const EmulatedRun& b) {
  return a.env == b.env && a.seeds == b.seeds && a.ik_seeds == b.ik_seeds && a.to_seeds == b.to_seeds &&
         a.problems == b.problems && a.backend == b.backend && a.gpu == b.gpu;
}

}  // namespace

std::vector<EmulatedRun> load_emulated_runs(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw ConfigError(fmt::format("{}: not a folder of traces", dir.string()));
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.is_regular_file() && core::is_trace_file_name(entry.path())) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw ConfigError(fmt::format("{}: no *.trace.json or *.trace.json.gz files", dir.string()));
  std::vector<EmulatedRun> runs;
  for (const auto& file : files) {
    EmulatedRun r;
    r.file = file.string();
    r.trace = core::read_trace(file);
    for (auto [field, key] :
         {std::pair{&r.env, "env"}, {&r.seeds, "seeds"}, {&r.storage, "storage"}, {&r.problems, "problems"}}) {
      *field = r.trace.source_text(key);
      if (field->empty())
        throw TraceError(fmt::format("{}: /source/{} is missing; it pairs a run with its FP32 run", r.file, key));
    }
    r.backend = r.trace.source_text("backend");
    r.gpu = r.trace.source_text("gpu");
    r.checks = r.trace.source_text("checks");
    r.ik_seeds = r.trace.source_text("ik_seeds");
    r.to_seeds = r.trace.source_text("to_seeds");
    r.native = r.storage == "fp16" || r.storage.rfind("fp8", 0) == 0;
    if (r.storage == "fp32") {
      r.config = core::uniform_precision(core::kFp32, "fp32");
    } else if (r.trace.precision_json.empty()) {
      throw TraceError(
          fmt::format("{}: storage '{}' but no /precision: which formats the run used is unknown", r.file, r.storage));
    } else {
      r.config =
          core::parse_precision_config(r.trace.precision_json, core::ConfigSyntax::kJson, r.file + " /precision");
    }
    runs.push_back(std::move(r));
  }
  return runs;
}

std::vector<EmulatedEstimate> estimate_emulated(const EmulatedInputs& in) {
  if (in.timing == nullptr) throw ConfigError("estimate_emulated: no converter timing");
  std::vector<EmulatedEstimate> out;
  for (const EmulatedRun& run : in.runs) {
    if (run.storage == "fp32") continue;
    const EmulatedRun* fp32 = nullptr;
    for (const EmulatedRun& r : in.runs)
      if (r.storage == "fp32" && same_problems(r, run)) fp32 = &r;
    if (fp32 == nullptr)
      throw TraceError(
          fmt::format("{}: no FP32 run of the same problems and seeds (env {}, seeds {}, {} problems, "
                      "backend {}) beside it",
                      run.file, run.env, run.seeds, run.problems, run.backend));
    // Per-call times: the FP32 run itself when a GPU measured it, else a GPU FP32 trace of the
    // same environment and seeds.
    const core::Trace* measurement = nullptr;
    std::string measurement_file = fp32->file;
    DeviceProfile measured_on = in.measured_on;
    if (fp32->backend == "cuda") {
      measurement = &fp32->trace;
      const std::string name = infer_trace_device(fp32->gpu, fp32->file);
      if (name.empty())
        throw ConfigError(fmt::format("{}: /source/gpu '{}' names no shipped device profile", fp32->file, fp32->gpu));
      measured_on = find_device_profile(name);
    } else {
      for (const core::Trace& m : in.fp32_measurements)
        if (m.source_field("env") == run.env && m.source_field("seeds") == run.seeds) measurement = &m;
      measurement_file = "(GPU FP32 trace of " + run.env + "/" + run.seeds + ")";
      if (measurement == nullptr)
        throw TraceError(fmt::format("{}: traced on {}, and no GPU FP32 trace of {}/{} gives its per-call times",
                                     run.file, run.backend, run.env, run.seeds));
    }
    const PricedSequence base = price_sequence(*measurement, fp32->trace);
    const PricedSequence config = price_sequence(*measurement, run.trace);
    const double fp32_pairs = mean_lbfgs_pairs(fp32->trace), config_pairs = mean_lbfgs_pairs(run.trace);
    for (const DeviceProfile& device : in.devices) {
      ModelOptions options = in.options;
      options.converter = in.timing->cost_for(run.config);
      if (run.native) options.placement = Placement::kSmInstructions;
      const TrafficModel model(measured_on, device, options);
      const Prediction fp32_run = model.predict(base.trace, run.config);
      const Prediction config_run = model.predict(config.trace, run.config);
      EmulatedEstimate e;
      e.env = run.env;
      e.seeds = run.seeds;
      e.config = run.config.name;
      e.storage = run.storage;
      e.sequence_backend = run.backend;
      e.device = device.name;
      e.fp32_file = fp32->file;
      e.config_file = run.file;
      e.measurement_file = measurement_file;
      e.native = run.native;
      e.placement = options.placement;
      e.fp32_calls = base.calls;
      e.config_calls = config.calls;
      e.exact_calls = config.exact_calls;
      e.interpolated_calls = config.interpolated_calls;
      e.pairs_priced_calls = config.pairs_priced_calls;
      e.fp32_lbfgs_pairs = fp32_pairs;
      e.config_lbfgs_pairs = config_pairs;
      e.work_ratio = config_run.total_fp32_us() / fp32_run.total_fp32_us();
      e.speedup = fp32_run.total_fp32_us() / config_run.total_us();
      e.bytes_only_speedup = fp32_run.total_fp32_us() / fp32_run.total_us();
      for (size_t p = 0; p < core::kPhaseNames.size(); ++p) {
        const auto phase = static_cast<core::Phase>(p);
        const double cfg_us = config_run.phase_us(phase), base_us = fp32_run.phase_fp32_us(phase);
        e.phase_speedup[p] = cfg_us > 0 && base_us > 0 ? base_us / cfg_us : 0.0;
        e.phase_work_ratio[p] = base_us > 0 ? config_run.phase_fp32_us(phase) / base_us : 0.0;
      }
      for (size_t i = 0; i < kTensorKernels.size(); ++i) {
        const std::string kernel = kTensorKernels[i];
        const double cfg_us = kernel_us(config_run, kernel, false), base_us = kernel_us(fp32_run, kernel, true);
        e.tensor_kernel_speedup[i] = cfg_us > 0 ? base_us / cfg_us : 0.0;
        const uint64_t base_calls = kernel_calls(fp32->trace, kernel);
        e.tensor_kernel_call_ratio[i] =
            base_calls > 0 ? static_cast<double>(kernel_calls(run.trace, kernel)) / static_cast<double>(base_calls)
                           : 0.0;
      }
      const bool measured_here =
          run.native && run.backend == "cuda" && fp32->backend == "cuda" && measured_on.name == device.name;
      if (measured_here) e.measured_speedup = kernel_time(fp32->trace) / kernel_time(run.trace);
      out.push_back(std::move(e));
    }
  }
  return out;
}

namespace {

std::string number(double x, const char* spec = "{:.4f}") {
  return x > 0 && std::isfinite(x) ? fmt::format(fmt::runtime(spec), x) : "";
}
const char* placement_name(Placement p) { return p == Placement::kSmInstructions ? "sm" : "lsu"; }
size_t phase_index(core::Phase p) { return static_cast<size_t>(p); }

}  // namespace

std::string emulated_csv(const std::vector<EmulatedEstimate>& estimates, const std::filesystem::path& base) {
  std::string csv =
      "env,seeds,config,storage,sequence_backend,device,placement,fp32_calls,config_calls,work_ratio,speedup,"
      "bytes_only_speedup,measured_speedup,ik_speedup,trajopt_speedup,geometric_speedup,ik_work_ratio,"
      "trajopt_work_ratio,geometric_work_ratio";
  for (const char* k : kTensorKernels) csv += fmt::format(",{0}_speedup,{0}_call_ratio", k);
  csv += ",exact_calls,interpolated_calls,fp32_trace,config_trace\n";
  for (const EmulatedEstimate& e : estimates) {
    csv +=
        fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}", e.env, e.seeds, e.config, e.storage, e.sequence_backend,
                    e.device, placement_name(e.placement), e.fp32_calls, e.config_calls, number(e.work_ratio),
                    number(e.speedup), number(e.bytes_only_speedup), number(e.measured_speedup));
    for (core::Phase p : {core::Phase::kIk, core::Phase::kTrajopt, core::Phase::kGeometric})
      csv += fmt::format(",{}", number(e.phase_speedup[phase_index(p)]));
    for (core::Phase p : {core::Phase::kIk, core::Phase::kTrajopt, core::Phase::kGeometric})
      csv += fmt::format(",{}", number(e.phase_work_ratio[phase_index(p)]));
    for (size_t i = 0; i < kTensorKernels.size(); ++i)
      csv += fmt::format(",{},{}", number(e.tensor_kernel_speedup[i]), number(e.tensor_kernel_call_ratio[i]));
    csv += fmt::format(",{},{},{},{}\n", e.exact_calls, e.interpolated_calls, path_for_report(e.fp32_file, base),
                       path_for_report(e.config_file, base));
  }
  return csv;
}

std::string emulated_json(const std::vector<EmulatedEstimate>& estimates, const std::string& command,
                          const std::filesystem::path& base) {
  nlohmann::ordered_json rows = nlohmann::ordered_json::array();
  for (const EmulatedEstimate& e : estimates) {
    nlohmann::ordered_json r = {{"env", e.env},
                                {"seeds", e.seeds},
                                {"config", e.config},
                                {"storage", e.storage},
                                {"sequence_backend", e.sequence_backend},
                                {"device", e.device},
                                {"placement", placement_name(e.placement)},
                                {"fp32_calls", e.fp32_calls},
                                {"config_calls", e.config_calls},
                                {"exact_calls", e.exact_calls},
                                {"interpolated_calls", e.interpolated_calls},
                                {"work_ratio", e.work_ratio},
                                {"speedup", e.speedup},
                                {"bytes_only_speedup", e.bytes_only_speedup}};
    r["measured_speedup"] =
        e.measured_speedup > 0 ? nlohmann::ordered_json(e.measured_speedup) : nlohmann::ordered_json();
    if (e.fp32_lbfgs_pairs >= 0 || e.config_lbfgs_pairs >= 0) {  // traces that record the pairs
      const auto pairs = [](double p) { return p >= 0 ? nlohmann::ordered_json(p) : nlohmann::ordered_json(); };
      r["lbfgs_pairs"] = {{"fp32", pairs(e.fp32_lbfgs_pairs)},
                          {"config", pairs(e.config_lbfgs_pairs)},
                          {"pairs_priced_calls", e.pairs_priced_calls}};
    }
    for (size_t p = 0; p < core::kPhaseNames.size(); ++p)
      if (e.phase_speedup[p] > 0)
        r["phases"][std::string(core::kPhaseNames[p])] = {{"speedup", e.phase_speedup[p]},
                                                          {"work_ratio", e.phase_work_ratio[p]}};
    for (size_t i = 0; i < kTensorKernels.size(); ++i)
      r["tensor_kernels"][kTensorKernels[i]] = {{"speedup", e.tensor_kernel_speedup[i]},
                                                {"call_ratio", e.tensor_kernel_call_ratio[i]}};
    r["fp32_trace"] = path_for_report(e.fp32_file, base);
    r["config_trace"] = path_for_report(e.config_file, base);
    r["per_call_times"] = path_for_report(e.measurement_file, base);
    rows.push_back(r);
  }
  return nlohmann::ordered_json{{"schema", "vapr.emulated/1"}, {"command", command}, {"runs", rows}}.dump(1) + "\n";
}

std::string emulated_markdown(const std::vector<EmulatedEstimate>& estimates, const std::string& command,
                              const std::filesystem::path& base) {
  std::string md = "# Estimates from the emulated runs\n\n";
  md += fmt::format("Command: `{}`\n\n", command);
  md +=
      "Each configuration is priced on the kernel sequence of a run planned under it (its attempts, iterations, "
      "trajectory optimisations and graph runs), every call at the FP32 per-call time a GPU measured for the same "
      "work, then at the configuration's formats with converter costs; against the FP32 run of the same problems "
      "and seeds. *work* is the FP32 time of the configuration's work over FP32's own (above 1: the narrow "
      "configuration makes the planner do more); *bytes only* prices FP32's sequence at the narrow formats, the "
      "estimate that ignores the extra work. *measured* is the GPU's own ratio of kernel time, for native runs on "
      "the device they were measured on. Native runs convert with SM instructions (placement sm).\n\n";
  md +=
      "| env | config | device | calls (cfg / fp32) | work | speedup | bytes only | measured | ik | trajopt | "
      "geometric | world coll. | self coll. | FK | BK |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const EmulatedEstimate& e : estimates) {
    md +=
        fmt::format("| {}/{} | {} ({}) | {} | {} / {} | {} | {} | {} | {} |", e.env, e.seeds, e.config,
                    placement_name(e.placement), e.device, e.config_calls, e.fp32_calls, number(e.work_ratio, "{:.3f}"),
                    number(e.speedup, "{:.3f}x"), number(e.bytes_only_speedup, "{:.3f}x"),
                    e.measured_speedup > 0 ? fmt::format("{:.3f}x", e.measured_speedup) : "-");
    for (core::Phase p : {core::Phase::kIk, core::Phase::kTrajopt, core::Phase::kGeometric}) {
      const double s = e.phase_speedup[phase_index(p)];
      md += s > 0 ? fmt::format(" {:.3f}x |", s) : " - |";
    }
    for (size_t i = 0; i < kTensorKernels.size(); ++i)
      md += fmt::format(" {:.3f}x ({:.2f}) |", e.tensor_kernel_speedup[i], e.tensor_kernel_call_ratio[i]);
    md += "\n";
  }
  md +=
      "\nTensor-kernel cells: speedup (calls under the configuration / calls at FP32). Phases: speedup of the "
      "phase's time (a phase FP32 never entered shows -).\n\n";
  std::string pairs_rows;  // one row per run: the pairs are its traces', whatever the device
  std::set<std::string> runs_with_pairs;
  for (const EmulatedEstimate& e : estimates)
    if ((e.fp32_lbfgs_pairs >= 0 || e.config_lbfgs_pairs >= 0) && runs_with_pairs.insert(e.config_file).second)
      pairs_rows +=
          fmt::format("| {}/{} | {} | {} | {} | {} |\n", e.env, e.seeds, e.config,
                      e.config_lbfgs_pairs >= 0 ? fmt::format("{:.2f}", e.config_lbfgs_pairs) : "-",
                      e.fp32_lbfgs_pairs >= 0 ? fmt::format("{:.2f}", e.fp32_lbfgs_pairs) : "-", e.pairs_priced_calls);
  if (!pairs_rows.empty())
    md +=
        "L-BFGS curvature pairs held per seed at a direction call (call-weighted mean of each trace's "
        "`lbfgs_pairs`); *priced by pairs*: the configuration's direction calls timed by the FP32 "
        "measurement's line of time against pairs for the same work:\n\n"
        "| env | config | pairs (cfg) | pairs (fp32) | priced by pairs |\n|---|---|---|---|---|\n" +
        pairs_rows + "\n";
  md += "Traces:\n\n";
  std::set<std::string> listed;
  for (const EmulatedEstimate& e : estimates)
    for (const std::string& f : {e.fp32_file, e.config_file})
      if (listed.insert(f).second) md += fmt::format("- `{}`\n", path_for_report(f, base));
  return md;
}

}  // namespace vapr::gpu_model
