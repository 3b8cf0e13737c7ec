// SM scaling fitted and validated on CUDA MPS slices (sm_scaling.h).
#include "vapr/gpu_model/sm_scaling.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>
#include <tuple>

#include "vapr/core/catalog.h"
#include "vapr/core/document.h"
#include "vapr/core/error.h"
#include "vapr/core/precision_config.h"

namespace vapr::gpu_model {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// Calls, time and tensor bytes of one kernel class in one trace.
struct ClassTotals {
  double calls = 0, us = 0, fp32_bytes = 0, stored_bytes = 0;
};

std::map<std::string, ClassTotals> class_totals(const core::Trace& t) {
  std::map<std::string, ClassTotals> out;
  for (const core::KernelInvocation& k : t.invocations) {
    ClassTotals& c = out[k.kernel];
    const double n = static_cast<double>(k.count());
    c.calls += n;
    c.us += k.time_us * n;
    for (const core::TensorAccess& a : k.tensors) {
      c.fp32_bytes += static_cast<double>(a.elements) * 4 * n;
      c.stored_bytes += static_cast<double>(a.bytes) * n;
    }
  }
  return out;
}

core::PrecisionConfig config_of(const SliceRun& r) {
  if (r.storage == "fp32") return core::uniform_precision(core::kFp32, "fp32");
  if (r.storage == "fp16") return core::uniform_precision(core::kFp16, "fp16");
  if (r.storage == "fp8") return core::uniform_precision(core::kE4M3Fn, "fp8");
  if (r.trace.precision_json.empty())
    throw TraceError(fmt::format("{}: storage '{}' without /precision", r.file, r.storage));
  return core::parse_precision_config(r.trace.precision_json, core::ConfigSyntax::kJson, r.file + " /precision");
}

bool is_native(const std::string& storage) { return storage == "fp16" || storage.rfind("fp8", 0) == 0; }

DeviceProfile slice_of(const DeviceProfile& whole, int sms) {
  DeviceProfile d = whole;
  d.sms.value = sms;
  d.name = fmt::format("{}@{}sm", whole.name, sms);
  return d;
}

// Per-call FP32 and configured predictions per kernel class of `calibration` on a slice.
std::map<std::string, std::pair<double, double>> predict_per_call(const core::Trace& calibration,
                                                                  const DeviceProfile& whole, int sms,
                                                                  const core::PrecisionConfig& config,
                                                                  const ModelOptions& options) {
  const TrafficModel model(whole, slice_of(whole, sms), options);
  const Prediction p = model.predict(calibration, config);
  std::map<std::string, std::tuple<double, double, double>> sums;
  for (const KernelPrediction& k : p.kernels) {
    auto& [calls, fp32, cfg] = sums[k.kernel];
    calls += static_cast<double>(k.invocations);
    fp32 += k.fp32_us;
    cfg += k.predicted_us;
  }
  std::map<std::string, std::pair<double, double>> out;
  for (const auto& [kernel, s] : sums) out[kernel] = {std::get<1>(s) / std::get<0>(s), std::get<2>(s) / std::get<0>(s)};
  return out;
}

using GroupKey = std::tuple<std::string, std::string, std::string, int>;  // env, seeds, storage, sms

}  // namespace

std::vector<SliceRun> load_slice_runs(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw ConfigError(fmt::format("{}: not a folder of MPS slice traces", dir.string()));
  const std::regex trial_dir("trial([0-9]+)"), slice_dir("mps([0-9]+)");
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file() || !core::is_trace_file_name(e.path())) continue;
    if (std::regex_match(e.path().parent_path().filename().string(), trial_dir) &&
        std::regex_match(e.path().parent_path().parent_path().filename().string(), slice_dir))
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw ConfigError(
        fmt::format("{}: no mps<P>/trial<k>/*.trace.json[.gz] (scripts/gpu/run_model_measurements.sh)", dir.string()));
  std::vector<SliceRun> runs;
  for (const fs::path& f : files) {
    SliceRun r;
    r.file = f.string();
    r.trace = core::read_trace(f);
    for (auto [field, key] : {std::pair{&r.env, "env"}, {&r.seeds, "seeds"}, {&r.storage, "storage"}}) {
      *field = r.trace.source_text(key);
      if (field->empty()) throw TraceError(fmt::format("{}: /source/{} is missing", r.file, key));
    }
    const std::string sms = r.trace.source_text("sms");
    if (sms.empty() || sms.find_first_not_of("0123456789") != std::string::npos || sms.size() > 6 || std::stoi(sms) < 1)
      throw TraceError(
          fmt::format("{}: /source/sms '{}': the SMs the run had are needed (traces captured before "
                      "they were recorded cannot be used)",
                      r.file, sms));
    r.sms = std::stoi(sms);
    r.trial = std::stoi(f.parent_path().filename().string().substr(5));
    runs.push_back(std::move(r));
  }
  return runs;
}

SliceValidation validate_slices(const std::vector<SliceRun>& runs, const DeviceProfile& device, const SliceSplit& split,
                                const ModelOptions& base_options, const ConverterTiming& timing) {
  SliceValidation v;
  v.split = split;
  v.device = device.name;
  for (const SliceRun& r : runs) v.whole_gpu_sms = std::max(v.whole_gpu_sms, r.sms);
  std::map<GroupKey, std::vector<const SliceRun*>> groups;
  for (const SliceRun& r : runs) groups[{r.env, r.seeds, r.storage, r.sms}].push_back(&r);
  // Calibration: the whole GPU's FP32 run, lowest trial.
  auto calibration = [&](const std::string& env, const std::string& seeds) -> const SliceRun& {
    const auto it = groups.find({env, seeds, "fp32", v.whole_gpu_sms});
    if (it == groups.end())
      throw TraceError(
          fmt::format("no FP32 trace of {}/{} on the whole GPU ({} SMs) to calibrate on", env, seeds, v.whole_gpu_sms));
    return **std::min_element(it->second.begin(), it->second.end(),
                              [](const SliceRun* a, const SliceRun* b) { return a->trial < b->trial; });
  };
  // Measured per-call times per class of a group: mean over trials and spread.
  struct Measured {
    double mean = 0, spread = 0, calls = 0, fp32_bytes = 0, stored_bytes = 0;
    int trials = 0;
  };
  auto measured = [&](const GroupKey& key) {
    std::map<std::string, std::vector<double>> per_call;
    std::map<std::string, Measured> out;
    for (const SliceRun* r : groups.at(key))
      for (const auto& [kernel, c] : class_totals(r->trace)) {
        per_call[kernel].push_back(c.us / c.calls);
        Measured& m = out[kernel];
        m.calls = c.calls;
        m.fp32_bytes = c.fp32_bytes;
        m.stored_bytes = c.stored_bytes;
      }
    for (auto& [kernel, m] : out) {
      const std::vector<double>& t = per_call[kernel];
      double sum = 0;
      for (double x : t) sum += x;
      m.mean = sum / static_cast<double>(t.size());
      m.spread = (*std::max_element(t.begin(), t.end()) - *std::min_element(t.begin(), t.end())) / m.mean;
      m.trials = static_cast<int>(t.size());
    }
    return out;
  };

  // 1. Fit u per kernel on the training FP32 points.
  std::vector<GroupKey> training;
  for (const auto& [key, list] : groups) {
    const auto& [env, seeds, storage, sms] = key;
    if (storage == "fp32" && sms < v.whole_gpu_sms && !split.is_test(sms, env)) training.push_back(key);
  }
  std::map<std::string, std::vector<double>> error_at;  // kernel -> squared log error per u step
  std::map<std::string, int> count;
  constexpr int kSteps = 100;
  for (const GroupKey& key : training) {
    const auto& [env, seeds, storage, sms] = key;
    const SliceRun& cal = calibration(env, seeds);
    const std::map<std::string, Measured> m = measured(key);
    for (const auto& [kernel, _] : m) {
      error_at[kernel].resize(kSteps + 1, 0.0);
      ++count[kernel];
    }
    for (int step = 0; step <= kSteps; ++step) {
      ModelOptions o = base_options;
      o.issue_demand.clear();
      o.default_issue_demand = step / static_cast<double>(kSteps);
      const auto predicted = predict_per_call(cal.trace, device, sms, core::uniform_precision(core::kFp32, "fp32"), o);
      for (const auto& [kernel, meas] : m)
        if (const auto it = predicted.find(kernel); it != predicted.end())
          error_at[kernel][step] += std::pow(std::log(it->second.first / meas.mean), 2);
    }
  }
  for (const auto& [kernel, errors] : error_at) {
    // Among equally good demands the largest (a kernel that never ran short of SMs in training
    // cannot show its demand; the largest assumes the most slowdown where it does).
    const double least = *std::min_element(errors.begin(), errors.end());
    int best = 0;
    for (int step = 0; step <= kSteps; ++step)
      if (errors[step] <= least * (1 + 1e-9) + 1e-15) best = step;
    v.fit.issue_demand[kernel] = static_cast<double>(best) / kSteps;
    v.fit.training_error[kernel] = std::sqrt(least / count[kernel]);
    v.fit.training_points[kernel] = count[kernel];
  }

  // 2. Predict every point below the whole GPU with the fit.
  ModelOptions fitted = base_options;
  fitted.issue_demand = v.fit.issue_demand;
  for (const auto& [key, list] : groups) {
    const auto& [env, seeds, storage, sms] = key;
    if (sms >= v.whole_gpu_sms) continue;
    const auto fp32_key = GroupKey{env, seeds, "fp32", sms};
    const auto whole_key = GroupKey{env, seeds, "fp32", v.whole_gpu_sms};
    if (!groups.count(fp32_key) || !groups.count(whole_key)) continue;
    const SliceRun& cal = calibration(env, seeds);
    const core::PrecisionConfig config = config_of(*list.front());
    ModelOptions o = fitted;
    o.converter = timing.cost_for(config);
    if (is_native(storage)) o.placement = Placement::kSmInstructions;
    const auto predicted = predict_per_call(cal.trace, device, sms, config, o);
    const auto here = measured(key), fp32_here = measured(fp32_key), whole = measured(whole_key);
    for (const auto& [kernel, m] : here) {
      const auto p = predicted.find(kernel);
      if (p == predicted.end() || !fp32_here.count(kernel) || !whole.count(kernel)) continue;
      SlicePoint pt;
      pt.env = env;
      pt.seeds = seeds;
      pt.storage = storage;
      pt.kernel = kernel;
      pt.sms = sms;
      pt.test = split.is_test(sms, env);
      pt.calls = m.calls;
      pt.measured_us = m.mean;
      pt.spread = m.spread;
      pt.trials = m.trials;
      pt.measured_fp32_us = fp32_here.at(kernel).mean;
      pt.whole_gpu_fp32_us = whole.at(kernel).mean;
      pt.predicted_fp32_us = p->second.first;
      pt.predicted_us = p->second.second;
      pt.byte_ratio = m.stored_bytes > 0 ? m.fp32_bytes / m.stored_bytes : 1.0;
      v.points.push_back(pt);
    }
  }
  return v;
}

std::string slice_fit_json(const SliceValidation& v, const std::string& command) {
  nlohmann::ordered_json kernels = nlohmann::ordered_json::object();
  for (const auto& [kernel, u] : v.fit.issue_demand)
    kernels[kernel] = {{"u", u},
                       {"training_points", v.fit.training_points.at(kernel)},
                       {"training_rms_log_error", v.fit.training_error.at(kernel)}};
  nlohmann::ordered_json j = {
      {"schema", "vapr.sm-scaling/1"},
      {"command", command},
      {"device", v.device},
      {"whole_gpu_sms", v.whole_gpu_sms},
      {"source",
       "fitted: FP32 per-call times of the training points (SM counts and environments outside the "
       "held-out split) of CUDA MPS slices, against the model's prediction from the whole GPU's trace"},
      {"held_out_sms", v.split.test_sms},
      {"held_out_envs", v.split.test_envs},
      {"issue_demand", kernels}};
  return j.dump(1) + "\n";
}

std::map<std::string, double> read_issue_demand(const fs::path& file) {
  const Json j = read_json_file(file);
  if (!j.is_object() || j.value("schema", "") != "vapr.sm-scaling/1" || !j.contains("issue_demand") ||
      !j["issue_demand"].is_object())
    throw ConfigError(fmt::format("{}: expected schema vapr.sm-scaling/1 with an issue_demand object", file.string()));
  std::map<std::string, double> out;
  for (const auto& [kernel, entry] : j["issue_demand"].items()) {
    const double u = entry.is_object() && entry.contains("u") && entry["u"].is_number() ? entry["u"].get<double>() : -1;
    if (!(u >= 0 && u <= 1))
      throw ConfigError(fmt::format("{}: /issue_demand/{}/u must be a number in [0, 1]", file.string(), kernel));
    out[kernel] = u;
  }
  return out;
}

std::string slice_points_csv(const SliceValidation& v) {
  std::string csv =
      "env,seeds,storage,kernel,sms,split,trials,calls,measured_us,spread,measured_fp32_us,whole_gpu_fp32_us,"
      "predicted_fp32_us,predicted_us,measured_speedup,predicted_speedup,byte_ratio\n";
  for (const SlicePoint& p : v.points)
    csv += fmt::format("{},{},{},{},{},{},{},{:.0f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f}\n",
                       p.env, p.seeds, p.storage, p.kernel, p.sms, p.test ? "test" : "train", p.trials, p.calls,
                       p.measured_us, p.spread, p.measured_fp32_us, p.whole_gpu_fp32_us, p.predicted_fp32_us,
                       p.predicted_us, p.measured_speedup(), p.predicted_speedup(), p.byte_ratio);
  return csv;
}

namespace {

struct Scores {
  int points = 0;
  double model_mean = 0, model_worst = 0, none_mean = 0, none_worst = 0, bytes_mean = 0, bytes_worst = 0;
};

Scores speedup_scores(const std::vector<const SlicePoint*>& pts) {
  Scores s;
  for (const SlicePoint* p : pts) {
    const double m = p->measured_speedup();
    const double e_model = 100 * std::fabs(p->predicted_speedup() - m), e_none = 100 * std::fabs(1.0 - m),
                 e_bytes = 100 * std::fabs(p->byte_ratio - m);
    s.model_mean += e_model, s.none_mean += e_none, s.bytes_mean += e_bytes;
    s.model_worst = std::max(s.model_worst, e_model), s.none_worst = std::max(s.none_worst, e_none);
    s.bytes_worst = std::max(s.bytes_worst, e_bytes);
    ++s.points;
  }
  if (s.points) s.model_mean /= s.points, s.none_mean /= s.points, s.bytes_mean /= s.points;
  return s;
}

}  // namespace

std::string slice_report_markdown(const SliceValidation& v, const std::string& command) {
  std::string md = fmt::format("# SM scaling on CUDA MPS slices ({})\n\nCommand: `{}`\n\n", v.device, command);
  std::string envs, sms;
  for (const std::string& e : v.split.test_envs) envs += (envs.empty() ? "" : ", ") + e;
  for (int s : v.split.test_sms) sms += (sms.empty() ? "" : ", ") + std::to_string(s);
  md += fmt::format(
      "Split, fixed before the fit: test points are those at {} SMs or in {}; the fit (issue demand u per kernel) "
      "saw only the FP32 training points. Every prediction starts from the FP32 trace of the same run on the whole "
      "GPU ({} SMs). A point is one kernel class of one run at one SM count, its time per call the mean over its "
      "trials. MPS restricts SMs only: the slices keep the whole GPU's L2 and DRAM, so a smaller GPU's cache and "
      "memory stay unvalidated here.\n\n",
      sms.empty() ? "no held-out SM count" : sms, envs.empty() ? "no held-out environment" : envs, v.whole_gpu_sms);

  std::vector<const SlicePoint*> test_fp32, test_narrow, train_fp32;
  for (const SlicePoint& p : v.points) {
    if (p.storage == "fp32")
      (p.test ? test_fp32 : train_fp32).push_back(&p);
    else if (p.test)
      test_narrow.push_back(&p);
  }
  auto within = [](const std::vector<const SlicePoint*>& pts, bool model) {
    int n = 0;
    for (const SlicePoint* p : pts) {
      const double predicted = model ? p->predicted_fp32_us : p->whole_gpu_fp32_us;
      n += std::fabs(predicted - p->measured_fp32_us) <= 0.1 * p->measured_fp32_us;
    }
    return n;
  };
  md += "## Kernel time per call at FP32 (test points)\n\n";
  md += "| predictor | points within 10% | of |\n|---|---|---|\n";
  md += fmt::format("| model | {} | {} |\n| no change (the whole GPU's time) | {} | {} |\n\n", within(test_fp32, true),
                    test_fp32.size(), within(test_fp32, false), test_fp32.size());
  md += fmt::format("Training points (FP32): the model puts {} of {} within 10%, no change {}.\n\n",
                    within(train_fp32, true), train_fp32.size(), within(train_fp32, false));

  md += "## Speedup of narrow storage per kernel class (test points, native FP16 / FP8)\n\n";
  const Scores s = speedup_scores(test_narrow);
  md += "| predictor | points | mean abs error (pp) | worst (pp) |\n|---|---|---|---|\n";
  md += fmt::format(
      "| model | {} | {:.2f} | {:.2f} |\n| no change (1.00) | {} | {:.2f} | {:.2f} |\n| byte ratio | {} | "
      "{:.2f} | {:.2f} |\n\n",
      s.points, s.model_mean, s.model_worst, s.points, s.none_mean, s.none_worst, s.points, s.bytes_mean,
      s.bytes_worst);
  md +=
      "Per SM count:\n\n| SMs | points | model mean / worst (pp) | no change mean / worst (pp) |\n|---|---|---|---|\n";
  std::set<int> counts;
  for (const SlicePoint* p : test_narrow) counts.insert(p->sms);
  for (int c : counts) {
    std::vector<const SlicePoint*> at;
    for (const SlicePoint* p : test_narrow)
      if (p->sms == c) at.push_back(p);
    const Scores sc = speedup_scores(at);
    md += fmt::format("| {} | {} | {:.2f} / {:.2f} | {:.2f} / {:.2f} |\n", c, sc.points, sc.model_mean, sc.model_worst,
                      sc.none_mean, sc.none_worst);
  }
  md += "\n## Fitted issue demand\n\n| kernel | u | training points | RMS log error |\n|---|---|---|---|\n";
  for (const auto& [kernel, u] : v.fit.issue_demand)
    md += fmt::format("| {} | {:.2f} | {} | {:.3f} |\n", kernel, u, v.fit.training_points.at(kernel),
                      v.fit.training_error.at(kernel));
  md += "\nEvery point, with its trials' spread: `points.csv`. The fit: `fit.json` (read by `vapr simulate`).\n";
  return md;
}

}  // namespace vapr::gpu_model
