// FP32 per-call weights of the planner's kernels (work_weights.h).
#include "vapr/planner/search/work_weights.h"

#include <fmt/format.h>

#include "vapr/core/error.h"
#include "vapr/core/provenance.h"
#include "vapr/core/trace.h"

namespace vapr::planner::search {

WorkWeights WorkWeights::from_trace_file(const std::filesystem::path& file) {
  core::Trace trace;
  try {
    trace = core::read_trace(file);
  } catch (const vapr::Error& e) {
    throw ConfigError(fmt::format("work weights: {}", e.what()));
  }
  if (const std::string storage = trace.source_field("storage"); !storage.empty() && storage != "fp32")
    throw ConfigError(fmt::format("work weights: {}: storage '{}', expected an FP32 trace", file.string(), storage));
  std::map<std::pair<std::string, std::string>, std::pair<double, double>> phase_sums;  // (us, calls)
  std::map<std::string, std::pair<double, double>> kernel_sums;
  for (const core::KernelInvocation& k : trace.invocations) {
    const double n = static_cast<double>(k.count());
    const std::string phase(core::kPhaseNames[static_cast<int>(k.phase)]);
    auto& p = phase_sums[{phase, k.kernel}];
    p.first += k.time_us * n;
    p.second += n;
    auto& q = kernel_sums[k.kernel];
    q.first += k.time_us * n;
    q.second += n;
  }
  WorkWeights w;
  for (const auto& [key, s] : phase_sums)
    if (s.second > 0) w.per_call_[key] = s.first / s.second;
  for (const auto& [kernel, s] : kernel_sums)
    if (s.second > 0) w.per_kernel_[kernel] = s.first / s.second;
  if (w.per_kernel_.empty()) throw ConfigError(fmt::format("work weights: {}: no kernel calls", file.string()));
  w.source_ = fmt::format("{} ({})", file.filename().string(), content_hash(file));
  return w;
}

double WorkWeights::work_us(const motion::Profile& profile) const {
  double us = 0;
  for (const auto& [phase, stat] : profile)
    for (const auto& [kernel, k] : stat.kernels) {
      if (k.calls == 0) continue;
      double weight = 0;
      if (const auto it = per_call_.find({phase, kernel}); it != per_call_.end()) {
        weight = it->second;
      } else if (const auto any = per_kernel_.find(kernel); any != per_kernel_.end()) {
        weight = any->second;
      } else {
        throw ConfigError(fmt::format("work weights {}: the planner called {} ({}), which the FP32 trace never ran",
                                      source_, kernel, phase));
      }
      us += weight * static_cast<double>(k.calls);
    }
  return us;
}

}  // namespace vapr::planner::search
