// The model's validation against real GPU runs (`vapr validate-model`).
//
// Native storage paths: the model, calibrated on an FP32 trace, predicts every kernel under
// FP16 (or FP8) storage of all five tensors with the conversion in SM instructions (today's
// paths); the FP16/FP8 trace of the same problems and seeds measures it. Planner behaviour may
// differ between the runs (attempts, graph seeding), so kernels are compared per call shape:
// records are grouped by (phase, kernel, launch grid, tensor elements), each group's mean time
// per call is compared, and phase and whole-run times weight the groups by the FP32 trace's
// call counts. Shapes the narrow trace lacks are counted and left out.
//
// Traffic proxy (bench/traffic_proxy.cu): kernels that move only a narrow format's bytes, with
// a stated number of integer instructions per value standing in for the conversion; the model
// predicts each width from the FP32 proxy trace.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "vapr/core/precision_config.h"
#include "vapr/core/trace.h"
#include "vapr/gpu_model/device_profile.h"
#include "vapr/gpu_model/traffic_model.h"

namespace vapr::gpu_model {

/// One call shape's measured and predicted times (all per call, microseconds).
struct ShapeComparison {
  std::string kernel;
  core::Phase phase = core::Phase::kOther;
  uint32_t grid = 0;
  uint64_t elements = 0;    ///< values of the first tensor it touches (0: none)
  uint64_t fp32_calls = 0;  ///< calls in the FP32 trace (the weight)
  double fp32_us = 0;       ///< measured FP32
  double measured_us = 0;   ///< measured under the narrow storage
  double predicted_us = 0;  ///< model
  double measured_speedup() const { return measured_us > 0 ? fp32_us / measured_us : 0; }
  double predicted_speedup() const { return predicted_us > 0 ? fp32_us / predicted_us : 0; }
  /// predicted / measured - 1.
  double time_error() const { return measured_us > 0 ? predicted_us / measured_us - 1 : 0; }
};

/// Totals of a set of shapes, weighted by FP32 call counts.
struct TimeTotals {
  double fp32_us = 0, measured_us = 0, predicted_us = 0;
  double measured_speedup() const { return measured_us > 0 ? fp32_us / measured_us : 0; }
  double predicted_speedup() const { return predicted_us > 0 ? fp32_us / predicted_us : 0; }
  /// (predicted - measured speedup) in percentage points.
  double speedup_error_pp() const { return 100.0 * (predicted_speedup() - measured_speedup()); }
  double time_error() const { return measured_us > 0 ? predicted_us / measured_us - 1 : 0; }
};

struct PathComparison {
  std::string label;    ///< e.g. "box_panda/default fp16"
  std::string storage;  ///< the narrow trace's source.storage
  std::vector<ShapeComparison> shapes;
  std::array<TimeTotals, core::kPhaseNames.size()> phases{};
  TimeTotals total;
  /// Only the kernels that move one of the five tensors. The others (L-BFGS, line search,
  /// smoothness, costs) move the same bytes under any storage, so the model keeps their time;
  /// where their measured time changes, the optimiser behaved differently (e.g. L-BFGS kept
  /// fewer curvature pairs), which no traffic model predicts.
  TimeTotals tensor_kernels;
  /// Bytes of the five tensors those kernels move (FP32 calls), at FP32 and under the
  /// configuration: the byte-ratio baseline predicts the tensor kernels' speedup as their ratio.
  double tensor_bytes_fp32 = 0, tensor_bytes = 0;
  double byte_ratio_speedup() const { return tensor_bytes > 0 ? tensor_bytes_fp32 / tensor_bytes : 0; }
  /// (byte-ratio - measured tensor-kernel speedup) in percentage points.
  double byte_ratio_error_pp() const { return 100.0 * (byte_ratio_speedup() - tensor_kernels.measured_speedup()); }
  size_t unmatched_shapes = 0;      ///< FP32 shapes the narrow trace does not have
  size_t kernels_within_10pct = 0;  ///< shapes whose time error is under 10 %
};

/// Compares one narrow trace with the model's prediction from the FP32 trace of the same run.
PathComparison compare_native_path(const core::Trace& fp32, const core::Trace& narrow,
                                   const core::PrecisionConfig& config, const TrafficModel& model,
                                   const std::string& label);

/// One proxy run: values, width, measured and predicted producer + consumer time.
struct ProxyComparison {
  uint64_t values = 0;
  int width = 32;
  double fp32_us = 0, measured_us = 0, predicted_us = 0;  ///< producer + consumer, per pair
  double predicted_dram_bytes = 0;                        ///< model, per pair
  double measured_speedup() const { return measured_us > 0 ? fp32_us / measured_us : 0; }
  double predicted_speedup() const { return predicted_us > 0 ? fp32_us / predicted_us : 0; }
  double speedup_error_pp() const { return 100.0 * (predicted_speedup() - measured_speedup()); }
  /// The two baselines every prediction stands beside: "no change" (1.00) and the byte ratio
  /// (FP32 bytes over packed bytes: floor(32 / width) values a word).
  double byte_ratio_speedup() const { return width >= 32 ? 1.0 : static_cast<double>(32 / width); }
  double no_change_error_pp() const { return 100.0 * (1.0 - measured_speedup()); }
  double byte_ratio_error_pp() const { return 100.0 * (byte_ratio_speedup() - measured_speedup()); }
};

struct ProxyValidation {
  std::string device;                        ///< the profile of the GPU the proxy ran on
  int sms = 0;                               ///< SMs the runtime reported (an MPS slice has fewer than the profile)
  std::string mps_active_thread_percentage;  ///< "" when the run was not under MPS
  double instructions_per_value = 0;
  std::vector<ProxyComparison> runs;
};

/// Reads DIR/proxy_measured.json and DIR/proxy_<N>_fp32.trace.json and predicts every width
/// (SM placement, the proxy's thread instructions per value) on the profile of the GPU named
/// in the file; a file recording fewer SMs than the profile (an MPS slice) gets the profile with
/// that SM count. The packed rows only (schema /2's native FP16/FP8 rows are not SM-instruction
/// conversions). Throws vapr::Error naming the file on bad input.
ProxyValidation compare_proxy(const std::filesystem::path& dir, const ModelOptions& options);

/// One kernel shape as Nsight Compute measured it (means over its profiled launches).
struct NcuShape {
  std::string kernel;  ///< the trace's name for it (fk_kernel -> forward_kinematics, ...)
  uint32_t grid = 0;
  uint64_t launches = 0;
  double dram_bytes = 0;  ///< read + write
  double l2_hit_pct = 0;
  double time_us = 0;
};

/// Reads `ncu --csv --metrics dram__bytes_read.sum,dram__bytes_write.sum,lts__t_sector_hit_rate.pct,
/// gpu__time_duration.sum` output (its ==PROF== lines skipped). Throws vapr::Error naming the
/// file and line for a row it cannot read.
std::vector<NcuShape> read_ncu_csv(const std::filesystem::path& file);

/// Model against ncu: DRAM bytes per launch of each shape the trace has too.
struct DramComparison {
  NcuShape measured;
  double predicted_bytes = 0;  ///< model, per invocation under the configuration (mean over the trace's records)
  double ratio() const { return measured.dram_bytes > 0 ? predicted_bytes / measured.dram_bytes : 0; }
};
std::vector<DramComparison> compare_dram_bytes(const core::Trace& fp32, const TrafficModel& model,
                                               const core::PrecisionConfig& config,
                                               const std::vector<NcuShape>& measured);

/// Thread instructions per value of bench/traffic_proxy.cu's stand-in conversion with `alu`
/// loop steps: 3 per step (shift, xor, add) and 3 for the lane's shift, mask and merge.
inline double proxy_instructions_per_value(int alu) { return 3.0 * alu + 3.0; }

}  // namespace vapr::gpu_model
