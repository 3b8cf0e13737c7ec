// `vapr simulate`'s engine; see simulation.h.
#include "vapr/gpu_model/simulation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>

#include "vapr/core/error.h"

namespace vapr::gpu_model {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

int source_seeds(const core::Trace& trace, const char* key, const std::string& file) {
  const std::string text = trace.source_text(key);
  if (text.empty()) return 0;
  size_t used = 0;
  long value = -1;
  try {
    value = std::stol(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || value <= 0 || value > 100'000'000)
    throw TraceError(fmt::format("{}: /source/{}: '{}' is not a positive seed count", file, key, text));
  return static_cast<int>(value);
}

}  // namespace

std::string infer_trace_device(const std::string& gpu, const std::filesystem::path& file) {
  const std::string g = lower(gpu);
  if (g.find("h100") != std::string::npos) return "h100_sxm5_80gb";
  if (g.find("h200") != std::string::npos) return "h200";
  if (g.find("2080 ti") != std::string::npos || g.find("2080ti") != std::string::npos) return "rtx_2080_ti";
  if (!g.empty()) return "";  // a GPU we have no profile for: never guess from the folder
  for (const auto& part : file.parent_path()) {
    const std::string p = lower(part.string());
    if (p == "h100") return "h100_sxm5_80gb";
    if (p == "h200") return "h200";
  }
  return "";
}

SimulationTrace load_simulation_trace(const std::filesystem::path& path, const std::string& trace_device) {
  SimulationTrace t;
  t.file = path.string();
  t.trace = core::read_trace(path);
  if (t.trace.invocations.empty()) throw TraceError(fmt::format("{}: the trace has no invocations", t.file));
  const std::string storage = t.trace.source_text("storage");
  if (!storage.empty() && storage != "fp32")
    throw TraceError(
        fmt::format("{}: /source/storage: '{}': simulate calibrates on FP32 traces "
                    "(traces/h100/<env>_<seeds>_fp32.trace.json)",
                    t.file, storage));
  t.env = t.trace.source_text("env");
  t.seeds = t.trace.source_text("seeds");
  t.gpu = t.trace.source_text("gpu");
  t.ik_seeds = source_seeds(t.trace, "ik_seeds", t.file);
  t.to_seeds = source_seeds(t.trace, "to_seeds", t.file);
  if (!t.env.empty()) {
    t.label = t.seeds.empty() ? t.env : t.env + "/" + t.seeds;
  } else {
    t.label = path.filename().string();
    const std::string suffix = ".trace.json";
    if (t.label.size() > suffix.size() && t.label.ends_with(suffix)) t.label.resize(t.label.size() - suffix.size());
  }
  const std::string device = trace_device.empty() ? infer_trace_device(t.gpu, path) : trace_device;
  if (device.empty())
    throw ConfigError(
        fmt::format("{}: /source/gpu '{}' names no shipped device profile; pass --trace-device "
                    "PROFILE for the GPU it was measured on",
                    t.file, t.gpu));
  t.measured_on = find_device_profile(device);
  return t;
}

std::vector<int> sweep_seed_counts(const std::vector<SimulationTrace>& traces) {
  std::set<int> seeds;
  for (int decade = 1; decade <= 10000; decade *= 10)
    for (int m : {1, 2, 5})
      if (m * decade <= 10000) seeds.insert(m * decade);
  for (const SimulationTrace& t : traces) {
    if (t.ik_seeds > 0) seeds.insert(t.ik_seeds);
    if (t.to_seeds > 0) seeds.insert(t.to_seeds);
  }
  return {seeds.begin(), seeds.end()};
}

namespace {

// Every trace on every device under every configuration.
void predict_every_run(SimulationResult& result, const std::function<void(const std::string&)>& say) {
  const SimulationInputs& in = result.inputs;
  for (size_t t = 0; t < in.traces.size(); ++t) {
    const SimulationTrace& trace = in.traces[t];
    for (size_t c = 0; c < in.configs.size(); ++c) {
      ModelOptions options = in.options;
      options.converter = in.configs[c].converter;
      for (size_t d = 0; d < in.devices.size(); ++d) {
        const TrafficModel model(trace.measured_on, in.devices[d], options);
        SimulationRun run{t, d, c, {}};
        try {
          run.prediction = model.predict(trace.trace, in.configs[c].config);
        } catch (const TraceError& e) {  // the model names the record, we add the file
          throw TraceError(fmt::format("{}: {}", trace.file, e.what()));
        }
        result.runs.push_back(std::move(run));
      }
    }
    say(fmt::format("simulate: {} ({} records, measured on {}): {} devices x {} configurations", trace.label,
                    trace.trace.invocations.size(), trace.measured_on.name, in.devices.size(), in.configs.size()));
  }
}

// The largest access of each tensor in each phase of each trace.
void collect_footprints(SimulationResult& result) {
  const SimulationInputs& in = result.inputs;
  for (size_t t = 0; t < in.traces.size(); ++t) {
    const SimulationTrace& trace = in.traces[t];
    std::map<std::pair<int, int>, uint64_t> largest;
    for (const core::KernelInvocation& k : trace.trace.invocations)
      for (const core::TensorAccess& a : k.tensors) {
        uint64_t& e = largest[{static_cast<int>(k.phase), static_cast<int>(a.tensor)}];
        e = std::max(e, a.elements);
      }
    for (const auto& [key, elements] : largest) {
      TensorFootprint f;
      f.trace = t;
      f.phase = static_cast<core::Phase>(key.first);
      f.tensor = static_cast<core::Tensor>(key.second);
      f.seeds = f.phase == core::Phase::kIk ? trace.ik_seeds : f.phase == core::Phase::kTrajopt ? trace.to_seeds : 0;
      f.elements = elements;
      result.footprints.push_back(f);
    }
  }
}

// The tensor sizes at every seed count of the sweep: values per seed (the largest any trace shows;
// every environment has the same shapes) times the seed count.
void sweep_tensor_sizes(SimulationResult& result, const std::function<void(const std::string&)>& say) {
  const SimulationInputs& in = result.inputs;
  std::map<std::pair<int, int>, double> per_seed;
  for (const TensorFootprint& f : result.footprints) {
    if (f.seeds <= 0) continue;
    double& v = per_seed[{static_cast<int>(f.phase), static_cast<int>(f.tensor)}];
    v = std::max(v, static_cast<double>(f.elements) / f.seeds);
  }
  for (int seeds : sweep_seed_counts(in.traces))
    for (const auto& [key, values] : per_seed)
      result.sweep.push_back({static_cast<core::Phase>(key.first), static_cast<core::Tensor>(key.second), seeds,
                              std::ceil(values * seeds)});
  if (per_seed.empty()) say("simulate: the traces carry no ik_seeds/to_seeds source fields: no tensor-size sweep");
}

// Predicted and FP32 times per device x configuration x seed setting, summed over the traces.
void sum_speedups(SimulationResult& result) {
  const SimulationInputs& in = result.inputs;
  std::vector<std::string> groups;
  for (const SimulationTrace& t : in.traces)
    if (std::find(groups.begin(), groups.end(), result.group_of(t)) == groups.end())
      groups.push_back(result.group_of(t));
  for (size_t d = 0; d < in.devices.size(); ++d)
    for (size_t c = 0; c < in.configs.size(); ++c)
      for (const std::string& g : groups) {
        SpeedupRow row;
        row.device = d;
        row.config = c;
        row.group = g;
        for (const SimulationRun& r : result.runs) {
          if (r.device != d || r.config != c || result.group_of(in.traces[r.trace]) != g) continue;
          ++row.traces;
          row.fp32_us += r.prediction.total_fp32_us();
          row.us += r.prediction.total_us();
          for (size_t p = 0; p < core::kPhaseNames.size(); ++p) {
            row.phase_fp32_us[p] += r.prediction.phase_fp32_us(static_cast<core::Phase>(p));
            row.phase_us[p] += r.prediction.phase_us(static_cast<core::Phase>(p));
          }
        }
        result.speedups.push_back(row);
      }
}

// Every batch trace under both placements, per item (run, phase, tensor kernel).
void predict_batch_sizes(SimulationResult& result, const std::function<void(const std::string&)>& say) {
  const SimulationInputs& in = result.inputs;
  std::vector<SimulationTrace>& batch = result.inputs.batch_traces;
  std::stable_sort(batch.begin(), batch.end(), [](const SimulationTrace& a, const SimulationTrace& b) {
    return std::pair(a.ik_seeds, a.to_seeds) < std::pair(b.ik_seeds, b.to_seeds);
  });
  for (size_t t = 0; t < batch.size(); ++t)
    for (size_t c = 0; c < in.configs.size(); ++c)
      for (const Placement placement : {Placement::kLoadStoreUnit, Placement::kSmInstructions}) {
        ModelOptions options = in.options;
        options.converter = in.configs[c].converter;
        options.placement = placement;
        for (size_t d = 0; d < in.devices.size(); ++d) {
          Prediction p;
          try {
            p = TrafficModel(batch[t].measured_on, in.devices[d], options)
                    .predict(batch[t].trace, in.configs[c].config);
          } catch (const TraceError& e) {
            throw TraceError(fmt::format("{}: {}", batch[t].file, e.what()));
          }
          auto add = [&](const std::string& item, double fp32_us, double us) {
            if (fp32_us > 0) result.batch_gain.push_back({t, d, c, placement, item, fp32_us, us});
          };
          add("run", p.total_fp32_us(), p.total_us());
          for (size_t ph = 0; ph < core::kPhaseNames.size(); ++ph)
            add(std::string(core::kPhaseNames[ph]), p.phase_fp32_us(static_cast<core::Phase>(ph)),
                p.phase_us(static_cast<core::Phase>(ph)));
          for (const char* kernel : kTensorKernels) {
            double fp32_us = 0, us = 0;
            for (const KernelPrediction& k : p.kernels)
              if (k.kernel == kernel) fp32_us += k.fp32_us, us += k.predicted_us;
            add(std::string(kernel), fp32_us, us);
          }
        }
      }
  if (!batch.empty())
    say(fmt::format("simulate: {} batch sizes x {} devices x {} configurations x 2 placements", batch.size(),
                    in.devices.size(), in.configs.size()));
}

}  // namespace

SimulationResult simulate(SimulationInputs inputs, const std::function<void(const std::string&)>& progress) {
  auto say = [&](const std::string& line) {
    if (progress) progress(line);
  };
  if (inputs.traces.empty()) throw ConfigError("simulate: no traces");
  if (inputs.configs.empty()) throw ConfigError("simulate: no precision configurations");
  if (inputs.devices.empty()) throw ConfigError("simulate: no device profiles");

  SimulationResult result;
  result.inputs = std::move(inputs);
  predict_every_run(result, say);
  collect_footprints(result);
  sweep_tensor_sizes(result, say);
  sum_speedups(result);
  predict_batch_sizes(result, say);
  return result;
}

}  // namespace vapr::gpu_model
