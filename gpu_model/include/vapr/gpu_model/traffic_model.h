// The memory-traffic model: from an FP32 kernel trace measured on one GPU to the predicted
// time of every kernel under a precision configuration, on any device profile.
//
// Per kernel invocation the model splits the measured FP32 time into a fixed launch part, a
// compute part and a DRAM part, t = launch + max(c, m) + (1 - overlap) * min(c, m), where m is
// the DRAM bytes over the bandwidth. DRAM bytes come from an L2 model that follows the five
// tensors across the kernel sequence: a tensor written by one kernel and read by a later one
// is served from L2 if it is still resident (LRU over whole tensors, capacity = usable
// fraction of L2); evicting a written tensor costs its write-back. Other buffers (joint
// angles, poses, the world) always go to DRAM and do not change with the format.
//
// Calibration uses the FP32 trace alone: c is solved from the measured time, and when the
// measured time is below launch + m (the L2 model overestimated the DRAM traffic) the DRAM
// part is scaled down by the ratio, and that scale is kept for the other configurations.
// Under a configuration the tensors shrink to their packed bytes (core/pack.h; a block-scaled
// tensor's scales included, PrecisionConfig::storage_bytes), and the converter cost enters where
// the conversion happens (a block format's conversion is timed as its element format's: the
// block's max-reduction and scale are not priced):
//   - Placement::kLoadStoreUnit (the proposed unit): a stage of the memory path converting
//     values_per_cycle_per_sm values per cycle of each occupied SM; the DRAM part becomes max(m, conversion
//     time), plus the pipeline latency once per kernel;
//   - Placement::kSmInstructions (today's FP16/FP8 paths): thread instructions per converted
//     value are added to the compute part, at 32 per warp scheduler and cycle.
// Moving to another device scales m by bandwidth and the L2 model by its capacity, and c by
// the clock and by how many SMs and waves the kernel gets (SmScaling::kOccupancy): a launch of
// G blocks occupies min(G, SMs) SMs and runs in W = ceil(G / (resident blocks per SM x SMs))
// waves (resident blocks from the block's warps and max_warps_per_sm). A latency-bound kernel
// takes as long per wave anywhere, so its time follows W; one that saturates the issue
// capacity of the SMs it occupies follows the occupied SMs, weighted by its issue demand u:
//   c' = c x (clock ratio) x max(W_target / W_trace, u x min(G, SMs_trace) / min(G, SMs_target)).
// A kernel that fills a fraction of one wave on both devices scales with the clock alone
// unless its issue demand saturates the fewer SMs it gets. u (the share of the occupied SMs'
// issue capacity a kernel needs at the trace's SM count; 1: throughput-bound, the linear
// scaling for a smaller device) comes per kernel from a fit on SM-restricted runs
// (gpu_model/sm_scaling.h), which the report names; kernels without one get
// default_issue_demand, and records without a launch shape W ratio 1 and every SM occupied.
// SmScaling::kLinear is the first round's model: c x (SMs x clock) ratio.
// The memory part m is the largest of three terms (MemoryTerms), each over the SMs a launch
// occupies where the resource is per SM:
//   DRAM:  the L2 model's DRAM bytes over the device's DRAM bandwidth;
//   L2:    every byte the kernel loads or stores (tensors at their stored size, other buffers)
//          over l2_bytes_per_cycle_per_sm x occupied SMs x clock, the L2 serving what stays
//          resident: what makes a narrow tensor faster although it never left L2;
//   LSU:   load/store thread instructions over lsu_lanes_per_sm x occupied SMs x clock. One
//          32-bit access per FP32 value; under SM placement a packed word brings floor(32 / w)
//          values per access, under LSU placement the unit hands the thread one FP32 value per
//          access, so the count does not change. Other buffers: one access per 4 bytes.
// A kernel with a fitted fixed time per call F (launch_fit.h) keeps F - launch out of c and m:
// that part does not move with the bytes and scales with the clock ratio across devices.
// Every parameter is stated in ModelOptions or the device profile (each with its source);
// none is fitted to the prediction it makes.
#pragma once

#include <array>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "vapr/core/converter_path.h"
#include "vapr/core/kernels.h"
#include "vapr/core/precision_config.h"
#include "vapr/core/trace.h"
#include "vapr/gpu_model/device_profile.h"

namespace vapr::gpu_model {

enum class Placement { kLoadStoreUnit, kSmInstructions };

/// The planner's four tensor kernels, which the reports break out: the two collision checks
/// and forward and backward kinematics.
inline constexpr std::array<const char*, 4> kTensorKernels = {
    core::kernel_name(core::kTensorKernelIds[0]), core::kernel_name(core::kTensorKernelIds[1]),
    core::kernel_name(core::kTensorKernelIds[2]), core::kernel_name(core::kTensorKernelIds[3])};

/// What converting one value costs (from the SystemC model's measurements, or stated).
struct ConverterCost {
  double latency_cycles = 2;                                          ///< LSU placement: pipeline latency, SM cycles
  double values_per_cycle_per_sm = core::kConverterValuesPerSmCycle;  ///< LSU placement: conversions per SM cycle
  /// SM placement: thread instructions per converted value (sim/'s sm_ops_per_value); a warp
  /// scheduler issues 32 of them (one warp instruction) a cycle.
  double sm_issue_slots_per_value = 1;
};

enum class SmScaling { kOccupancy, kLinear };

/// Which terms bound the memory part (traffic_model.h): DRAM alone is the first round's model.
struct MemoryTerms {
  bool l2 = true;
  bool lsu = true;
};
/// "dram", "dram+l2", "dram+lsu" or "dram+l2+lsu" (the default).
std::string memory_terms_name(MemoryTerms terms);
/// The inverse of memory_terms_name; throws vapr::ConfigError naming `option` for anything else.
MemoryTerms parse_memory_terms(std::string_view text, std::string_view option);

struct ModelOptions {
  Placement placement = Placement::kLoadStoreUnit;
  ConverterCost converter;
  double l2_usable_fraction = 0.75;  ///< share of L2 that keeps the five tensors between kernels
  double overlap = 0.8;              ///< how far compute and DRAM time overlap, 0..1
  double launch_us = 2.0;            ///< fixed time of one kernel launch that neither scales
  /// Fixed time per call of kernels, fitted on measured traces (launch_fit.h): the launch plus
  /// the latency a call pays whatever it moves. The part above launch_us is taken out of the
  /// calibration, does not change with the format, and scales with the clock across devices.
  std::map<std::string, double> fixed_us_by_kernel;
  bool measured_bandwidth = true;  ///< use measured copy bandwidth where a profile has one
  SmScaling sm_scaling = SmScaling::kOccupancy;
  MemoryTerms memory_terms;
  std::map<std::string, double> issue_demand;  ///< kernel name -> u, 0..1 (fitted)
  double default_issue_demand = 1.0;           ///< u of kernels not in issue_demand
};

/// One trace record's prediction (times are for all record.count() invocations).
struct KernelPrediction {
  std::string kernel;
  core::Phase phase = core::Phase::kOther;
  uint64_t invocations = 0;
  double measured_us = 0;        ///< the trace's FP32 time on the trace's device
  double fp32_us = 0;            ///< model: FP32 on the target device
  double predicted_us = 0;       ///< model: the configuration on the target device
  double dram_bytes_fp32 = 0;    ///< model: DRAM bytes at FP32 (target device's L2)
  double dram_bytes = 0;         ///< model: DRAM bytes under the configuration
  double l2_bytes_fp32 = 0;      ///< every byte loaded or stored at FP32 (through L2)
  double l2_bytes = 0;           ///< ... under the configuration
  double tensor_bytes_fp32 = 0;  ///< the five tensors' bytes at FP32 (before L2)
  double tensor_bytes = 0;       ///< ... under the configuration
  double convert_us = 0;         ///< converter time inside predicted_us (exposed part)
};

struct Prediction {
  std::string device;
  std::string config;
  std::vector<KernelPrediction> kernels;

  double total_fp32_us() const;
  double total_us() const;
  double speedup() const { return total_fp32_us() / total_us(); }
  double phase_fp32_us(core::Phase phase) const;
  double phase_us(core::Phase phase) const;
};

class TrafficModel {
 public:
  /// `trace_device`: where the FP32 trace was measured; `target`: the device to predict.
  TrafficModel(DeviceProfile trace_device, DeviceProfile target, ModelOptions options);

  /// Throws vapr::ConfigError for options out of range and vapr::TraceError for a trace that
  /// is not FP32 (source.storage must be "fp32" or absent, every tensor 4 bytes a value).
  Prediction predict(const core::Trace& fp32_trace, const core::PrecisionConfig& config) const;

  const ModelOptions& options() const { return options_; }

 private:
  DeviceProfile trace_device_, target_;
  ModelOptions options_;
};

}  // namespace vapr::gpu_model
