// Pricing a run planned under a precision configuration: a narrow configuration changes what
// the planner does (more attempts, trajectory optimisations, graph runs), not only the bytes
// each call moves, so the estimate starts from that run's own kernel sequence.
//
// The sequence may come from any backend that issues the same kernels (the CPU backend does:
// `vapr trace compare` shows it against a GPU run); its times are not used. Each of its calls
// gets the per-call time that an FP32 trace measured on the GPU for the same work: the same
// phase, kernel, tensor sizes and other bytes (exact), or else the same kernel's measured
// per-call times interpolated linearly in the call's size (tensor values plus other bytes),
// clamped to the smallest measured time below the measured range and scaled in proportion
// above it. An L-BFGS direction call's time follows the curvature pairs its seeds hold, which a
// narrow configuration changes with the same shapes: where both traces record them, that call
// is priced by the pairs it held (PricedSequence::pairs_priced_calls). The result is an FP32
// trace of the configuration's work, which the traffic model then prices at the
// configuration's formats.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "vapr/core/precision_config.h"
#include "vapr/core/trace.h"
#include "vapr/gpu_model/converter_timing.h"
#include "vapr/gpu_model/device_profile.h"
#include "vapr/gpu_model/traffic_model.h"

namespace vapr::gpu_model {

struct PricedSequence {
  core::Trace trace;                ///< the sequence, storage fp32, times from the FP32 measurement
  uint64_t calls = 0;               ///< invocations in the sequence
  uint64_t exact_calls = 0;         ///< priced by a measured call of the same work
  uint64_t interpolated_calls = 0;  ///< priced from the same kernel at other sizes
  /// Of the exact calls, lbfgs_direction calls priced by the pairs they held: where both traces
  /// record `lbfgs_pairs` and the measurement held at least two pair counts for that work, the
  /// time is the measurement's least-squares line of time against pairs, read at the call's
  /// pairs (clamped to the measured range).
  uint64_t pairs_priced_calls = 0;
};

/// Throws vapr::TraceError when the sequence calls a kernel the FP32 trace never measured, or
/// when `fp32_measured` is not an FP32 trace with times.
PricedSequence price_sequence(const core::Trace& fp32_measured, const core::Trace& sequence);

/// One planner run as a trace of a folder of captures: what it planned and under what.
struct EmulatedRun {
  std::string file;
  std::string env, seeds, backend, gpu, storage, checks, problems, ik_seeds, to_seeds;
  core::PrecisionConfig config;  ///< from the trace's "precision" (FP32 when absent)
  bool native = false;           ///< stored natively (fp16, fp8): measured times are the configuration's own
  core::Trace trace;
};

/// Reads every *.trace.json[.gz] in `dir`. Throws TraceError naming a file that is malformed or
/// lacks the source fields that pair runs (env, seeds, storage, problems).
std::vector<EmulatedRun> load_emulated_runs(const std::filesystem::path& dir);

/// A configuration's run against the FP32 run of the same problems and seeds, on one device.
struct EmulatedEstimate {
  std::string env, seeds, config, storage, sequence_backend, device;
  std::string fp32_file, config_file, measurement_file;
  bool native = false;
  Placement placement = Placement::kLoadStoreUnit;
  uint64_t fp32_calls = 0, config_calls = 0;         ///< kernel calls of the two runs
  uint64_t exact_calls = 0, interpolated_calls = 0;  ///< how the configuration's calls were priced
  double work_ratio = 0;          ///< FP32 time of the configuration's work / FP32 time of FP32's work
  double speedup = 0;             ///< whole run, the configuration's own sequence at its formats
  double bytes_only_speedup = 0;  ///< FP32's sequence at the configuration's formats (the old estimate)
  std::array<double, core::kPhaseNames.size()> phase_speedup{};  ///< 0 where the phase has no time
  std::array<double, core::kPhaseNames.size()> phase_work_ratio{};
  /// world_collision, self_collision, forward_kinematics, backward_kinematics: all phases.
  std::array<double, 4> tensor_kernel_speedup{};
  std::array<double, 4> tensor_kernel_call_ratio{};
  double measured_speedup = 0;  ///< native runs measured on this device: FP32 kernel time / native; else 0
  /// lbfgs_direction calls priced by their pairs, and the pairs held per seed (call-weighted
  /// mean) in the two runs' traces; 0 / negative where a trace does not record them.
  uint64_t pairs_priced_calls = 0;
  double fp32_lbfgs_pairs = -1, config_lbfgs_pairs = -1;
};

struct EmulatedInputs {
  std::vector<EmulatedRun> runs;               ///< FP32 and configuration runs, paired by source fields
  std::vector<core::Trace> fp32_measurements;  ///< GPU FP32 traces for runs traced off the GPU
  DeviceProfile measured_on;                   ///< where fp32_measurements were measured (GPU runs name their own)
  std::vector<DeviceProfile> devices;
  ModelOptions options;
  const ConverterTiming* timing = nullptr;
};

/// Every configuration run with an FP32 partner (same env, seeds, seed counts, problems,
/// backend) on every device. A run with no partner is an error naming it. Native runs are
/// priced with Placement::kSmInstructions (the GPU converted with instructions).
std::vector<EmulatedEstimate> estimate_emulated(const EmulatedInputs& in);

/// The estimates as emulated.csv (one row per run and device), emulated.json (schema
/// vapr.emulated/1, with `command`) and emulated.md; files named relative to `base`.
std::string emulated_csv(const std::vector<EmulatedEstimate>& estimates, const std::filesystem::path& base);
std::string emulated_json(const std::vector<EmulatedEstimate>& estimates, const std::string& command,
                          const std::filesystem::path& base);
std::string emulated_markdown(const std::vector<EmulatedEstimate>& estimates, const std::string& command,
                              const std::filesystem::path& base);

}  // namespace vapr::gpu_model
