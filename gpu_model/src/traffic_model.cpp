// The memory-traffic model; see traffic_model.h for the equations.
#include "vapr/gpu_model/traffic_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <list>

#include "vapr/core/error.h"
#include "vapr/core/pack.h"

namespace vapr::gpu_model {
namespace {

using core::Access;
using core::KernelInvocation;
using core::Tensor;

// LRU over whole tensors; sizes in bytes at the current configuration.
class L2State {
 public:
  explicit L2State(double capacity) : capacity_(capacity) {}

  /// DRAM bytes of one invocation's tensor accesses, given each tensor's bytes.
  double access(const KernelInvocation& k, const std::array<double, core::kTensorCount>& bytes) {
    double dram = 0;
    for (const core::TensorAccess& t : k.tensors) {
      const int id = static_cast<int>(t.tensor);
      const double size = bytes[id];
      if (size > capacity_) {  // streams through: never resident
        erase(id);
        dram += size;
        continue;
      }
      const bool resident = find(id) != lru_.end();
      if (t.access == Access::kRead) {
        if (!resident) dram += size;
        touch(id, size, /*dirty=*/resident && find(id)->dirty);
      } else {
        touch(id, size, /*dirty=*/true);
      }
      dram += evict();
    }
    return dram;
  }

 private:
  struct Entry {
    int id;
    double size;
    bool dirty;
  };
  std::list<Entry>::iterator find(int id) {
    return std::find_if(lru_.begin(), lru_.end(), [id](const Entry& e) { return e.id == id; });
  }
  void erase(int id) {
    if (auto it = find(id); it != lru_.end()) {
      used_ -= it->size;
      lru_.erase(it);
    }
  }
  void touch(int id, double size, bool dirty) {
    erase(id);
    lru_.push_front({id, size, dirty});
    used_ += size;
  }
  double evict() {
    double written = 0;
    while (used_ > capacity_ && !lru_.empty()) {
      const Entry& last = lru_.back();
      if (last.dirty) written += last.size;
      used_ -= last.size;
      lru_.pop_back();
    }
    return written;
  }
  double capacity_;
  double used_ = 0;
  std::list<Entry> lru_;
};

// DRAM bytes of every record (all its invocations), following loops and repeats: the first
// execution, then the steady state of a second one for the remaining executions.
std::vector<double> dram_bytes(const core::Trace& trace, double capacity, const core::PrecisionConfig& config) {
  L2State l2(capacity);
  std::vector<double> out(trace.invocations.size(), 0.0);
  auto bytes_of = [&](const KernelInvocation& k) {
    std::array<double, core::kTensorCount> b{};
    for (const core::TensorAccess& t : k.tensors)
      b[static_cast<int>(t.tensor)] = static_cast<double>(config.storage_bytes(t.tensor, t.elements));
    return b;
  };
  auto run_record = [&](size_t i) {
    const KernelInvocation& k = trace.invocations[i];
    const auto b = bytes_of(k);
    const double other = static_cast<double>(k.other_read_bytes + k.other_write_bytes);
    const double first = l2.access(k, b) + other;
    const double again = k.repeat > 1 ? l2.access(k, b) + other : 0.0;
    return first + again * (k.repeat - 1);
  };
  const auto& records = trace.invocations;
  for (size_t i = 0; i < records.size();) {
    size_t end = i + 1;
    if (records[i].loop_id != 0)
      while (end < records.size() && records[end].loop_id == records[i].loop_id) ++end;
    for (size_t r = i; r < end; ++r) out[r] = run_record(r);
    const uint32_t passes = records[i].loop_count;
    if (passes > 1)
      for (size_t r = i; r < end; ++r) out[r] += run_record(r) * (passes - 1);
    i = end;
  }
  return out;
}

double bandwidth_bytes_per_us(const DeviceProfile& d, bool measured) {
  const double gbps =
      measured && d.measured_copy_bandwidth_gbps ? d.measured_copy_bandwidth_gbps->value : d.dram_bandwidth_gbps.value;
  return gbps * 1e3;  // 1e9 B/s = 1e3 B/us
}

double sm_cycles_per_us(const DeviceProfile& d) { return d.sms.value * d.sm_clock_mhz.value; }

// Blocks of a launch (0 for a record without a launch shape).
double launch_blocks(const KernelInvocation& k) {
  return static_cast<double>(k.grid[0]) * std::max(1u, k.grid[1]) * std::max(1u, k.grid[2]);
}

// SMs a launch of G blocks occupies: min(G, SMs). A record without a launch shape (a trace from
// before shapes were recorded) counts every SM as occupied.
double occupied_sms(const KernelInvocation& k, const DeviceProfile& d) {
  const double blocks = launch_blocks(k);
  return blocks > 0 ? std::min(blocks, d.sms.value) : d.sms.value;
}

// Waves of a launch on a device: blocks over the blocks all SMs hold at once, a block's warps
// against max_warps_per_sm (registers and shared memory are not in the trace, so this is the
// most that can be resident). 0 when the record has no launch shape.
double waves(const KernelInvocation& k, const DeviceProfile& d) {
  const double blocks = launch_blocks(k);
  const double threads = static_cast<double>(k.block[0]) * std::max(1u, k.block[1]) * std::max(1u, k.block[2]);
  if (blocks <= 0 || threads <= 0) return 0;
  const double resident_per_sm = std::max(1.0, std::floor(d.max_warps_per_sm.value / std::ceil(threads / 32.0)));
  return std::ceil(blocks / (resident_per_sm * d.sms.value));
}

// The compute part's factor from the trace device to the target (traffic_model.h).
double compute_factor(const KernelInvocation& k, const DeviceProfile& from, const DeviceProfile& to,
                      const ModelOptions& o) {
  if (o.sm_scaling == SmScaling::kLinear) return sm_cycles_per_us(from) / sm_cycles_per_us(to);
  const double clock = from.sm_clock_mhz.value / to.sm_clock_mhz.value;
  const auto it = o.issue_demand.find(k.kernel);
  const double u = it != o.issue_demand.end() ? it->second : o.default_issue_demand;
  const double issue = u * occupied_sms(k, from) / occupied_sms(k, to);
  // A latency-bound kernel takes as long per wave on any device: its time follows the wave count.
  const double waves_from = waves(k, from), waves_to = waves(k, to);
  const double wave_ratio = waves_from > 0 ? waves_to / waves_from : 1.0;
  return clock * std::max(wave_ratio, issue);
}

// What one invocation moves through L2 and the load/store units under `formats`.
struct Accesses {
  double l2_bytes = 0;  ///< every byte loaded or stored
  double lsu_ops = 0;   ///< load/store thread instructions
};
Accesses accesses(const KernelInvocation& k, const core::PrecisionConfig& config, Placement placement) {
  Accesses a;
  const double other = static_cast<double>(k.other_read_bytes + k.other_write_bytes);
  a.l2_bytes = other;
  a.lsu_ops = other / 4.0;
  for (const core::TensorAccess& t : k.tensors) {
    const double packed = static_cast<double>(config.storage_bytes(t.tensor, t.elements));
    a.l2_bytes += packed;
    // SM placement loads packed words; the LSU unit hands over one FP32 value per access.
    a.lsu_ops += placement == Placement::kSmInstructions ? packed / 4.0 : static_cast<double>(t.elements);
  }
  return a;
}

// The memory part: the largest of the DRAM, L2 and LSU terms (traffic_model.h).
double memory_time(double dram_bytes, const Accesses& a, double invocations, const KernelInvocation& k,
                   const DeviceProfile& d, double dram_bytes_per_us, const MemoryTerms& terms) {
  double t = dram_bytes / dram_bytes_per_us;
  const double occupied_cycles_per_us = occupied_sms(k, d) * d.sm_clock_mhz.value;
  if (terms.l2)
    t = std::max(t, invocations * a.l2_bytes / (d.l2_bytes_per_cycle_per_sm.value * occupied_cycles_per_us));
  if (terms.lsu) t = std::max(t, invocations * a.lsu_ops / (d.lsu_lanes_per_sm.value * occupied_cycles_per_us));
  return t;
}

void check_options(const ModelOptions& o) {
  auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  if (!in(o.l2_usable_fraction, 0.0, 1.0))
    throw ConfigError(fmt::format("model option l2_usable_fraction = {} is outside [0, 1]", o.l2_usable_fraction));
  if (!in(o.overlap, 0.0, 1.0))
    throw ConfigError(fmt::format("model option overlap = {} is outside [0, 1]", o.overlap));
  if (!in(o.launch_us, 0.0, 1e6))
    throw ConfigError(fmt::format("model option launch_us = {} must be finite and >= 0", o.launch_us));
  const ConverterCost& c = o.converter;
  if (!in(c.latency_cycles, 0.0, 1e6))
    throw ConfigError(fmt::format("converter latency_cycles = {} must be finite and >= 0", c.latency_cycles));
  if (!in(c.values_per_cycle_per_sm, 1e-9, 1e6))
    throw ConfigError(
        fmt::format("converter values_per_cycle_per_sm = {} must be finite and > 0", c.values_per_cycle_per_sm));
  if (!in(c.sm_issue_slots_per_value, 0.0, 1e6))
    throw ConfigError(
        fmt::format("converter sm_issue_slots_per_value = {} must be finite and >= 0", c.sm_issue_slots_per_value));
  if (!in(o.default_issue_demand, 0.0, 1.0))
    throw ConfigError(fmt::format("model option default_issue_demand = {} is outside [0, 1]", o.default_issue_demand));
  for (const auto& [kernel, us] : o.fixed_us_by_kernel)
    if (!in(us, 0.0, 1e6))
      throw ConfigError(fmt::format("model option fixed_us of {} = {} must be finite and >= 0", kernel, us));
  for (const auto& [kernel, u] : o.issue_demand)
    if (!in(u, 0.0, 1.0))
      throw ConfigError(fmt::format("model option issue_demand of {} = {} is outside [0, 1]", kernel, u));
}

// t = launch + max(c, m) + (1 - o) * min(c, m)
double combine(double launch, double c, double m, double overlap) {
  return launch + std::max(c, m) + (1.0 - overlap) * std::min(c, m);
}

}  // namespace

std::string memory_terms_name(MemoryTerms terms) {
  return std::string("dram") + (terms.l2 ? "+l2" : "") + (terms.lsu ? "+lsu" : "");
}

MemoryTerms parse_memory_terms(std::string_view text, std::string_view option) {
  for (const bool l2 : {false, true})
    for (const bool lsu : {false, true})
      if (text == memory_terms_name({l2, lsu})) return {l2, lsu};
  throw ConfigError(fmt::format("{} {}: expected dram, dram+l2, dram+lsu or dram+l2+lsu", option, text));
}

double Prediction::total_fp32_us() const {
  double t = 0;
  for (const KernelPrediction& k : kernels) t += k.fp32_us;
  return t;
}
double Prediction::total_us() const {
  double t = 0;
  for (const KernelPrediction& k : kernels) t += k.predicted_us;
  return t;
}
double Prediction::phase_fp32_us(core::Phase phase) const {
  double t = 0;
  for (const KernelPrediction& k : kernels) t += k.phase == phase ? k.fp32_us : 0.0;
  return t;
}
double Prediction::phase_us(core::Phase phase) const {
  double t = 0;
  for (const KernelPrediction& k : kernels) t += k.phase == phase ? k.predicted_us : 0.0;
  return t;
}

TrafficModel::TrafficModel(DeviceProfile trace_device, DeviceProfile target, ModelOptions options)
    : trace_device_(std::move(trace_device)), target_(std::move(target)), options_(options) {
  check_options(options_);
}

Prediction TrafficModel::predict(const core::Trace& trace, const core::PrecisionConfig& config) const {
  const std::string storage = trace.source_field("storage");
  if (!storage.empty() && storage != "fp32")
    throw TraceError(fmt::format("the model calibrates on FP32 traces; this trace's storage is '{}'", storage));
  for (size_t i = 0; i < trace.invocations.size(); ++i)
    for (const core::TensorAccess& t : trace.invocations[i].tensors)
      if (t.bytes < t.elements * 4 || t.bytes > t.elements * 4 + 64)  // FP32, maybe aligned
        throw TraceError(fmt::format("/invocations/{}: tensor '{}' has {} bytes for {} values: not an FP32 trace", i,
                                     core::tensor_name(t.tensor), t.bytes, t.elements));
  const core::PrecisionConfig fp32;
  const double trace_l2 = trace_device_.l2_bytes() * options_.l2_usable_fraction;
  const double target_l2 = target_.l2_bytes() * options_.l2_usable_fraction;
  const std::vector<double> calib_bytes = dram_bytes(trace, trace_l2, fp32);
  const std::vector<double> target_fp32_bytes = dram_bytes(trace, target_l2, fp32);
  const std::vector<double> target_bytes = dram_bytes(trace, target_l2, config);

  const double trace_bw = bandwidth_bytes_per_us(trace_device_, options_.measured_bandwidth);
  const double target_bw = bandwidth_bytes_per_us(target_, options_.measured_bandwidth);
  const double o = options_.overlap;

  Prediction p;
  p.device = target_.name;
  p.config = config.name;
  for (size_t i = 0; i < trace.invocations.size(); ++i) {
    const KernelInvocation& k = trace.invocations[i];
    const double n = static_cast<double>(k.count());
    KernelPrediction kp;
    kp.kernel = k.kernel;
    kp.phase = k.phase;
    kp.invocations = k.count();
    kp.measured_us = k.time_us * n;
    // Calibrate on the trace device: solve for the compute part c (all invocations together).
    const double launch = options_.launch_us * n;
    // A fitted fixed time per call: its part above the launch is latency the bytes do not move.
    const auto fitted = options_.fixed_us_by_kernel.find(k.kernel);
    const double fixed =
        fitted != options_.fixed_us_by_kernel.end()
            ? std::min(std::max(fitted->second - options_.launch_us, 0.0) * n, std::max(kp.measured_us - launch, 0.0))
            : 0.0;
    const double fixed_target = fixed * trace_device_.sm_clock_mhz.value / target_.sm_clock_mhz.value;
    const double busy = std::max(kp.measured_us - launch - fixed, 0.0);
    const Accesses at_fp32 = accesses(k, fp32, options_.placement);
    const Accesses at_cfg = accesses(k, config, options_.placement);
    const MemoryTerms& terms = options_.memory_terms;
    double m = memory_time(calib_bytes[i], at_fp32, n, k, trace_device_, trace_bw, terms);
    double memory_scale = 1.0;
    double c;
    if (busy < m) {  // faster than the memory terms allow (the L2 model overestimated): scale them
      memory_scale = m > 0 ? busy / m : 1.0;
      m = busy;
      c = 0.0;
    } else if (busy >= (2.0 - o) * m) {
      c = busy - (1.0 - o) * m;
    } else {
      c = o < 1.0 ? (busy - m) / (1.0 - o) : 0.0;
    }
    // Predict on the target device.
    const double c_target = c * compute_factor(k, trace_device_, target_, options_);
    const double m_fp32 = memory_scale * memory_time(target_fp32_bytes[i], at_fp32, n, k, target_, target_bw, terms);
    const double m_cfg = memory_scale * memory_time(target_bytes[i], at_cfg, n, k, target_, target_bw, terms);
    double converted = 0;  // values that pass through a converter
    for (const core::TensorAccess& t : k.tensors)
      if (!config.formats[static_cast<int>(t.tensor)].is_fp32()) converted += static_cast<double>(t.elements);
    converted *= n;
    double c_cfg = c_target;
    double m_path = m_cfg;
    double latency = 0;
    if (converted > 0) {
      const ConverterCost& cc = options_.converter;
      // Converters sit in every SM: only the SMs the launch occupies convert.
      const double occupied_cycles_per_us = occupied_sms(k, target_) * target_.sm_clock_mhz.value;
      if (options_.placement == Placement::kLoadStoreUnit) {
        const double convert_time = converted / (cc.values_per_cycle_per_sm * occupied_cycles_per_us);
        m_path = std::max(m_cfg, convert_time);
        latency = n * cc.latency_cycles / target_.sm_clock_mhz.value;
      } else {
        // Each warp scheduler issues one warp instruction, i.e. 32 thread instructions, a cycle.
        c_cfg += converted * cc.sm_issue_slots_per_value /
                 (32.0 * target_.warp_schedulers_per_sm.value * occupied_cycles_per_us);
      }
    }
    kp.fp32_us = combine(launch, c_target, m_fp32, o) + fixed_target;
    kp.predicted_us = combine(launch, c_cfg, m_path, o) + latency + fixed_target;
    kp.convert_us = kp.predicted_us - combine(launch, c_target, m_cfg, o) - fixed_target;
    kp.dram_bytes_fp32 = target_fp32_bytes[i];
    kp.dram_bytes = target_bytes[i];
    kp.l2_bytes_fp32 = at_fp32.l2_bytes * n;
    kp.l2_bytes = at_cfg.l2_bytes * n;
    for (const core::TensorAccess& t : k.tensors) {
      kp.tensor_bytes_fp32 += static_cast<double>(t.bytes) * n;
      kp.tensor_bytes += static_cast<double>(config.storage_bytes(t.tensor, t.elements)) * n;
    }
    p.kernels.push_back(kp);
  }
  return p;
}

}  // namespace vapr::gpu_model
