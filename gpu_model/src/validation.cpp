// The model against measured GPU runs (validation.h).
#include "vapr/gpu_model/validation.h"

#include <fmt/format.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <tuple>

#include "vapr/core/catalog.h"
#include "vapr/core/error.h"
#include "vapr/gpu_model/simulation.h"

namespace vapr::gpu_model {
namespace {

using ShapeKey = std::tuple<int, std::string, uint32_t, uint64_t>;

ShapeKey key_of(const core::KernelInvocation& k) {
  return {static_cast<int>(k.phase), k.kernel, k.grid[0], k.tensors.empty() ? 0 : k.tensors[0].elements};
}

struct Sum {
  uint64_t calls = 0;
  double us = 0;
};

std::map<ShapeKey, Sum> measured_by_shape(const core::Trace& trace) {
  std::map<ShapeKey, Sum> out;
  for (const core::KernelInvocation& k : trace.invocations) {
    Sum& s = out[key_of(k)];
    s.calls += k.count();
    s.us += k.time_us * static_cast<double>(k.count());
  }
  return out;
}

}  // namespace

PathComparison compare_native_path(const core::Trace& fp32, const core::Trace& narrow,
                                   const core::PrecisionConfig& config, const TrafficModel& model,
                                   const std::string& label) {
  const Prediction prediction = model.predict(fp32, config);
  std::map<ShapeKey, Sum> predicted;
  for (size_t i = 0; i < fp32.invocations.size(); ++i) {
    Sum& s = predicted[key_of(fp32.invocations[i])];
    s.calls += prediction.kernels[i].invocations;
    s.us += prediction.kernels[i].predicted_us;
  }
  const std::map<ShapeKey, Sum> base = measured_by_shape(fp32);
  const std::map<ShapeKey, Sum> meas = measured_by_shape(narrow);
  PathComparison out;
  out.label = label;
  out.storage = narrow.source_field("storage");
  for (const auto& [key, b] : base) {
    const auto it = meas.find(key);
    if (it == meas.end() || it->second.calls == 0) {
      ++out.unmatched_shapes;
      continue;
    }
    ShapeComparison c;
    c.phase = static_cast<core::Phase>(std::get<0>(key));
    c.kernel = std::get<1>(key);
    c.grid = std::get<2>(key);
    c.elements = std::get<3>(key);
    c.fp32_calls = b.calls;
    c.fp32_us = b.us / static_cast<double>(b.calls);
    c.measured_us = it->second.us / static_cast<double>(it->second.calls);
    const Sum& p = predicted.at(key);
    c.predicted_us = p.us / static_cast<double>(p.calls);
    if (std::abs(c.time_error()) < 0.10) ++out.kernels_within_10pct;
    const double w = static_cast<double>(c.fp32_calls);
    auto add = [&](TimeTotals* t) {
      t->fp32_us += w * c.fp32_us;
      t->measured_us += w * c.measured_us;
      t->predicted_us += w * c.predicted_us;
    };
    add(&out.phases[static_cast<int>(c.phase)]);
    add(&out.total);
    if (c.elements > 0) add(&out.tensor_kernels);
    out.shapes.push_back(c);
  }
  return out;
}

ProxyValidation compare_proxy(const std::filesystem::path& dir, const ModelOptions& options) {
  const std::filesystem::path file = dir / "proxy_measured.json";
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("{}: cannot open (written by bench/traffic_proxy)", file.string()));
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
    if (j.at("schema") != "vapr.traffic-proxy/1") throw Error(fmt::format("{}: schema is not vapr.traffic-proxy/1", file.string()));
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("{}: {}", file.string(), e.what()));
  }
  ProxyValidation out;
  const std::string profile = infer_trace_device(j.value("gpu", ""), file);
  if (profile.empty()) throw Error(fmt::format("{}: no device profile for GPU \"{}\"", file.string(), j.value("gpu", "")));
  const DeviceProfile device = find_device_profile(profile);
  out.device = device.name;
  ModelOptions o = options;
  o.placement = Placement::kSmInstructions;
  out.instructions_per_value = proxy_instructions_per_value(j.at("alu_ops_per_value").get<int>());
  o.converter.sm_issue_slots_per_value = out.instructions_per_value;
  const TrafficModel model(device, device, o);
  std::map<uint64_t, double> fp32_time;
  for (const auto& r : j.at("runs"))
    if (r.at("width") == 32) fp32_time[r.at("values").get<uint64_t>()] = r.at("produce_us").get<double>() + r.at("consume_us").get<double>();
  for (const auto& r : j.at("runs")) {
    ProxyComparison c;
    c.values = r.at("values").get<uint64_t>();
    c.width = r.at("width").get<int>();
    if (c.width == 32) continue;
    c.fp32_us = fp32_time.at(c.values);
    c.measured_us = r.at("produce_us").get<double>() + r.at("consume_us").get<double>();
    const core::Trace trace = core::read_trace(dir / fmt::format("proxy_{}_fp32.trace.json", c.values));
    core::PrecisionConfig config;
    config.name = fmt::format("{}-bit", c.width);
    bool found = false;
    for (const core::NamedFormat& e : core::kCatalog)
      if (e.format.width() == c.width) {
        config.format(core::Tensor::kOutSpheres) = e.format;
        found = true;
        break;
      }
    if (!found) throw Error(fmt::format("{}: no catalog format is {} bits wide", file.string(), c.width));
    const Prediction p = model.predict(trace, config);
    double calls = 0;
    for (const KernelPrediction& k : p.kernels) {
      c.predicted_us += k.predicted_us;
      c.predicted_dram_bytes += k.dram_bytes;
      calls += static_cast<double>(k.invocations);
    }
    const double pairs = calls / 2;  // producer + consumer records
    c.predicted_us /= pairs;
    c.predicted_dram_bytes /= pairs;
    out.runs.push_back(c);
  }
  return out;
}

}  // namespace vapr::gpu_model
