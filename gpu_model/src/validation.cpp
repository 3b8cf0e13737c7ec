// The model against measured GPU runs (validation.h).
#include "vapr/gpu_model/validation.h"

#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <tuple>

#include "vapr/core/catalog.h"
#include "vapr/core/document.h"
#include "vapr/core/error.h"
#include "vapr/core/kernels.h"
#include "vapr/core/number.h"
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
  std::map<ShapeKey, std::pair<double, double>> bytes;  // FP32 and configured tensor bytes, all calls
  for (const core::KernelInvocation& k : fp32.invocations)
    for (const core::TensorAccess& t : k.tensors) {
      auto& b = bytes[key_of(k)];
      b.first += static_cast<double>(t.bytes) * static_cast<double>(k.count());
      b.second += static_cast<double>(config.storage_bytes(t.tensor, t.elements)) * static_cast<double>(k.count());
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
    if (c.elements > 0) {
      add(&out.tensor_kernels);
      const auto moved = bytes.find(key);
      if (moved != bytes.end()) out.tensor_bytes_fp32 += moved->second.first, out.tensor_bytes += moved->second.second;
    }
    out.shapes.push_back(c);
  }
  return out;
}

ProxyValidation compare_proxy(const std::filesystem::path& dir, const ModelOptions& options) {
  const std::filesystem::path file = dir / "proxy_measured.json";
  if (!std::filesystem::exists(file))
    throw Error(fmt::format("{}: cannot open (written by bench/traffic_proxy)", file.string()));
  nlohmann::json j;
  try {
    j = vapr::read_json_file(file);
    const auto schema = j.at("schema");
    if (schema != "vapr.traffic-proxy/1" && schema != "vapr.traffic-proxy/2")
      throw Error(fmt::format("{}: schema is not vapr.traffic-proxy/1 or /2", file.string()));
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("{}: {}", file.string(), e.what()));
  }
  ProxyValidation out;
  const std::string profile = infer_trace_device(j.value("gpu", ""), file);
  if (profile.empty())
    throw Error(fmt::format("{}: no device profile for GPU \"{}\"", file.string(), j.value("gpu", "")));
  DeviceProfile device = find_device_profile(profile);
  out.device = device.name;
  out.sms = static_cast<int>(device.sms.value);
  if (j.contains("sms")) {
    out.sms = static_cast<int>(check_whole(file.string() + ": field 'sms'", j.at("sms").get<double>(), 1, 1024));
    if (out.sms != static_cast<int>(device.sms.value)) {
      device.sms.value = out.sms;
      device.sms.source = "the SM count the proxy's runtime reported (an MPS slice of the profile's GPU)";
    }
  }
  if (j.contains("mps_active_thread_percentage") && j.at("mps_active_thread_percentage").is_string())
    out.mps_active_thread_percentage = j.at("mps_active_thread_percentage").get<std::string>();
  ModelOptions o = options;
  o.placement = Placement::kSmInstructions;
  out.instructions_per_value = proxy_instructions_per_value(j.at("alu_ops_per_value").get<int>());
  o.converter.sm_issue_slots_per_value = out.instructions_per_value;
  const TrafficModel model(device, device, o);
  std::map<uint64_t, double> fp32_time;
  std::map<uint64_t, core::Trace> traces;
  // Schema /2 adds native FP16/FP8 rows; the SM-instruction model prices the packed rows only.
  const auto packed = [](const nlohmann::json& r) { return r.value("path", "packed") == "packed"; };
  for (const auto& r : j.at("runs"))
    if (packed(r) && r.at("width") == 32)
      fp32_time[r.at("values").get<uint64_t>()] = r.at("produce_us").get<double>() + r.at("consume_us").get<double>();
  for (const auto& r : j.at("runs")) {
    if (!packed(r)) continue;
    ProxyComparison c;
    c.values = r.at("values").get<uint64_t>();
    c.width = r.at("width").get<int>();
    if (c.width == 32) continue;
    c.fp32_us = fp32_time.at(c.values);
    c.measured_us = r.at("produce_us").get<double>() + r.at("consume_us").get<double>();
    auto trace_it = traces.find(c.values);  // every width of a size predicts from the same FP32 trace
    if (trace_it == traces.end())
      trace_it =
          traces.emplace(c.values, core::read_trace(dir / fmt::format("proxy_{}_fp32.trace.json", c.values))).first;
    const core::Trace& trace = trace_it->second;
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

namespace {

// Splits one CSV line of quoted fields ("a","b,c",...).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (char ch : line) {
    if (ch == '"')
      quoted = !quoted;
    else if (ch == ',' && !quoted) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  out.push_back(cur);
  return out;
}

// "motion::<unnamed>::candidates_kernel(motion::LbfgsView, ...)" -> "lbfgs_candidates".
std::string trace_kernel_name(const std::string& ncu_name) {
  std::string id = ncu_name.substr(0, ncu_name.find('('));
  if (const size_t colon = id.rfind("::"); colon != std::string::npos) id = id.substr(colon + 2);
  const std::optional<core::Kernel> kernel = core::kernel_of_cuda_function(id);
  return kernel ? core::kernel_name(*kernel) : id;
}

}  // namespace

std::vector<NcuShape> read_ncu_csv(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("{}: cannot open", file.string()));
  struct Launch {
    std::string kernel;
    uint32_t grid = 0;
    double read = 0, write = 0, hit = 0, ns = 0;
  };
  std::map<std::string, Launch> launches;  // by ncu's launch ID
  std::vector<std::string> order;
  std::string line;
  int line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.rfind("==", 0) == 0 || line.empty()) continue;
    const std::vector<std::string> f = csv_fields(line);
    if (!header) {
      if (f.size() < 15 || f[0] != "ID" || f[4] != "Kernel Name" || f[12] != "Metric Name")
        throw Error(fmt::format("{}:{}: not an ncu --csv metrics table (header {})", file.string(), line_no, line));
      header = true;
      continue;
    }
    if (f.size() < 15) throw Error(fmt::format("{}:{}: {} fields, expected 15", file.string(), line_no, f.size()));
    std::string number = f[14];
    number.erase(std::remove(number.begin(), number.end(), ','), number.end());
    double value = 0;
    try {
      value = std::stod(number);
    } catch (const std::exception&) {
      throw Error(fmt::format("{}:{}: metric value '{}' is not a number", file.string(), line_no, f[14]));
    }
    const std::string& unit = f[13];
    const double scale = unit == "byte"    ? 1
                         : unit == "Kbyte" ? 1e3
                         : unit == "Mbyte" ? 1e6
                         : unit == "Gbyte" ? 1e9
                         : unit == "ns"    ? 1
                         : unit == "us"    ? 1e3
                         : unit == "ms"    ? 1e6
                                           : 1;
    if (!launches.count(f[0])) order.push_back(f[0]);
    Launch& l = launches[f[0]];
    l.kernel = trace_kernel_name(f[4]);
    l.grid = static_cast<uint32_t>(std::strtoul(f[8].c_str() + (f[8].empty() ? 0 : 1), nullptr, 10));  // "(125, 1, 1)"
    if (f[12] == "dram__bytes_read.sum")
      l.read = value * scale;
    else if (f[12] == "dram__bytes_write.sum")
      l.write = value * scale;
    else if (f[12] == "lts__t_sector_hit_rate.pct")
      l.hit = value;
    else if (f[12] == "gpu__time_duration.sum")
      l.ns = value * scale;
  }
  if (!header) throw Error(fmt::format("{}: no ncu CSV table", file.string()));
  std::map<std::pair<std::string, uint32_t>, NcuShape> shapes;
  for (const std::string& id : order) {
    const Launch& l = launches[id];
    NcuShape& s = shapes[{l.kernel, l.grid}];
    s.kernel = l.kernel;
    s.grid = l.grid;
    ++s.launches;
    s.dram_bytes += l.read + l.write;
    s.l2_hit_pct += l.hit;
    s.time_us += l.ns / 1000.0;
  }
  std::vector<NcuShape> out;
  for (auto& [key, s] : shapes) {
    const double n = static_cast<double>(s.launches);
    s.dram_bytes /= n;
    s.l2_hit_pct /= n;
    s.time_us /= n;
    out.push_back(s);
  }
  return out;
}

std::vector<DramComparison> compare_dram_bytes(const core::Trace& fp32, const TrafficModel& model,
                                               const core::PrecisionConfig& config,
                                               const std::vector<NcuShape>& measured) {
  const Prediction p = model.predict(fp32, config);
  std::map<std::pair<std::string, uint32_t>, std::pair<double, double>> predicted;  // bytes, invocations
  for (size_t i = 0; i < fp32.invocations.size(); ++i) {
    auto& acc = predicted[{fp32.invocations[i].kernel, fp32.invocations[i].grid[0]}];
    acc.first += p.kernels[i].dram_bytes;
    acc.second += static_cast<double>(p.kernels[i].invocations);
  }
  std::vector<DramComparison> out;
  for (const NcuShape& m : measured) {
    const auto it = predicted.find({m.kernel, m.grid});
    if (it == predicted.end() || it->second.second == 0) continue;
    out.push_back({m, it->second.first / it->second.second});
  }
  return out;
}

}  // namespace vapr::gpu_model
