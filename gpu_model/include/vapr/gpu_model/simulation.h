// `vapr simulate`'s engine: FP32 kernel traces x precision configurations x device profiles
// through the traffic model, plus the five tensors' sizes against seed counts.
//
// Inputs are loaded here with errors that name the file (a trace that is not FP32, a GPU that
// maps to no profile, a converter table without the configuration's formats); what to load by
// default (which traces, which configuration) is the command's business (cli/).
//
// Traces are expected as the planner's capture writes them, with "source" fields "gpu",
// "env", "seeds" (default|large), "ik_seeds", "to_seeds" and "storage" (strings or numbers).
// The seed counts give the tensors' per-seed sizes: every tensor is [B,H,S,4] (closest_pt
// [B,S,4]) with B = seeds x line-search points, so its values divided by the phase's seeds is
// a constant of the planner, and the sweep scales it to any seed count.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "vapr/core/precision_config.h"
#include "vapr/core/trace.h"
#include "vapr/gpu_model/converter_timing.h"
#include "vapr/gpu_model/device_profile.h"
#include "vapr/gpu_model/traffic_model.h"

namespace vapr::gpu_model {

/// An FP32 trace with what its "source" says about it.
struct SimulationTrace {
  std::string file;
  std::string label;               ///< "<env>/<seeds>", or the file name without .trace.json
  std::string env, seeds;          ///< source fields ("" when absent)
  std::string gpu;                 ///< source.gpu ("" when absent)
  int ik_seeds = 0, to_seeds = 0;  ///< source fields; 0 when absent
  DeviceProfile measured_on;       ///< the profile the trace calibrates on
  core::Trace trace;
};

/// The shipped profile for a trace's GPU: from source.gpu ("NVIDIA H100 80GB HBM3" ->
/// h100_sxm5_80gb, H200 -> h200, 2080 Ti -> rtx_2080_ti), else from a folder of the path
/// named h100/h200. "" when neither tells (Orin's power mode is never guessed).
std::string infer_trace_device(const std::string& gpu, const std::filesystem::path& file);

/// Reads an FP32 trace. `trace_device`: a profile name or path that overrides the inferred one.
/// Throws vapr::TraceError (malformed, not FP32, no records) or vapr::ConfigError (no profile).
SimulationTrace load_simulation_trace(const std::filesystem::path& file, const std::string& trace_device = "");

/// A precision configuration with the converter cost it gets from the timing table.
struct SimulationConfig {
  std::string file;  ///< "" when built in code
  core::PrecisionConfig config;
  ConverterCost converter;
};

struct SimulationInputs {
  std::vector<SimulationTrace> traces;
  std::vector<SimulationConfig> configs;
  std::vector<DeviceProfile> devices;
  ModelOptions options;           ///< placement and model parameters; the converter is per config
  std::string converter_file;     ///< where the converter costs came from
  std::string block_timing_file;  ///< where block-format tensors' converter costs came from ("" : none)
  std::string issue_demand_file;  ///< where options.issue_demand came from ("" : none, u = default for all)
  std::string launch_fit_file;    ///< where options.fixed_us_by_kernel came from ("" : none)
  /// FP32 traces of one environment at several batch sizes (IK / TO seeds), for the batch size
  /// at which a configuration first gains (BatchGainPoint); may be empty.
  std::vector<SimulationTrace> batch_traces;
};

/// One prediction: traces[trace] on devices[device] under configs[config].
struct SimulationRun {
  size_t trace = 0, device = 0, config = 0;
  Prediction prediction;
};

/// The largest access of one tensor in one phase of a trace (its buffer size).
struct TensorFootprint {
  size_t trace = 0;
  core::Phase phase = core::Phase::kOther;
  core::Tensor tensor = core::Tensor::kOutSpheres;
  int seeds = 0;          ///< the phase's seeds (ik_seeds or to_seeds); 0 when unknown
  uint64_t elements = 0;  ///< values
};

/// Tensor sizes at one seed count, from the per-seed values the traces show.
struct SweepPoint {
  core::Phase phase = core::Phase::kIk;
  core::Tensor tensor = core::Tensor::kOutSpheres;
  int seeds = 0;
  double elements = 0;
};

/// Whole-run and per-phase totals of a group of runs (all environments of one seed setting).
struct SpeedupRow {
  size_t device = 0, config = 0;
  std::string group;  ///< the traces' seed setting, or "all" when they name none
  size_t traces = 0;
  double fp32_us = 0, us = 0;
  std::array<double, core::kPhaseNames.size()> phase_fp32_us{}, phase_us{};
  double speedup() const { return us > 0 ? fp32_us / us : 0.0; }
  /// 0 when the phase has no time in these traces.
  double phase_speedup(core::Phase p) const {
    const int i = static_cast<int>(p);
    return phase_us[i] > 0 ? phase_fp32_us[i] / phase_us[i] : 0.0;
  }
};

/// A configuration's predicted speedup at one batch size, for the whole run, one phase or one
/// tensor kernel (all its calls in all phases).
struct BatchGainPoint {
  size_t trace = 0, device = 0, config = 0;  ///< trace: into SimulationInputs::batch_traces
  Placement placement = Placement::kLoadStoreUnit;
  std::string item;  ///< "run", a phase name ("ik", "trajopt", ...) or one of kTensorKernels
  double fp32_us = 0, us = 0;
  double speedup() const { return us > 0 ? fp32_us / us : 0.0; }
};

/// The speedup a configuration must reach to count as a gain.
inline constexpr double kFirstGainSpeedup = 1.05;

struct SimulationResult {
  SimulationInputs inputs;
  std::vector<SimulationRun> runs;  ///< every trace x device x config
  std::vector<TensorFootprint> footprints;
  std::vector<SweepPoint> sweep;     ///< phases ik and trajopt, where the seeds are known
  std::vector<SpeedupRow> speedups;  ///< per device x config x seed setting
  /// batch_traces (sorted by IK then TO seeds) x device x config x placement x item.
  std::vector<BatchGainPoint> batch_gain;

  /// The seed setting a trace's runs are grouped under.
  std::string group_of(const SimulationTrace& t) const { return t.seeds.empty() ? "all" : t.seeds; }
};

/// Runs every prediction. `progress` (may be empty) gets one line per step.
SimulationResult simulate(SimulationInputs inputs, const std::function<void(const std::string&)>& progress = {});

/// Seed counts of the sweep: 1, 2, 5, 10, ... 10000, plus every seed count in the traces.
std::vector<int> sweep_seed_counts(const std::vector<SimulationTrace>& traces);

}  // namespace vapr::gpu_model
