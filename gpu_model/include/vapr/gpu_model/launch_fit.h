// The fixed time of one kernel call, per kernel class, fitted on measured FP32 traces instead of
// one assumed constant (ModelOptions::launch_us).
//
// Every record of every trace is a point: its bytes per call (the five tensors at FP32 plus the
// other buffers) and its measured time per call, weighted by its calls. Per kernel name a
// weighted least-squares line t = fixed + slope x bytes is fitted over all points of all
// traces (several batch sizes, so the bytes spread); `fixed` is what a call costs whatever it
// moves: launch, the first wave's latency, the reduction tail. A class is used only when its
// points span at least kMinByteSpread in bytes per call and come from at least two traces, and
// when the intercept is not negative; its fixed time is the intercept, at most the smallest
// measured time per call (no call's fixed part can exceed the fastest call). Otherwise the
// fallback (the constant) stays, and the fit says why. Overlap is not fitted here.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "vapr/gpu_model/simulation.h"

namespace vapr::gpu_model {

inline constexpr double kMinByteSpread = 4.0;  ///< largest / smallest bytes per call of a class

struct KernelLaunchFit {
  std::string kernel;
  size_t points = 0, traces = 0;
  double calls = 0;
  double min_bytes = 0, max_bytes = 0;  ///< per call
  double min_us = 0;                    ///< smallest measured time per call
  double fixed_us = 0;                  ///< the fixed time used: the intercept, at most min_us
  double intercept_us = 0;              ///< the fitted line's intercept
  bool clamped = false;                 ///< fixed_us is min_us (the intercept was larger)
  double us_per_mb = 0;                 ///< fitted slope, us per 1e6 bytes
  double r2 = 0;                        ///< weighted coefficient of determination
  bool used = false;
  std::string why;  ///< why not used ("" when used)
};

struct LaunchFit {
  std::vector<std::string> traces;  ///< the files fitted on
  double fallback_us = 0;
  std::vector<KernelLaunchFit> kernels;
  /// kernel -> fixed us per call, for the classes used.
  std::map<std::string, double> launch_us() const;
};

/// Fits every kernel class of the FP32 traces. Throws vapr::ConfigError for no traces.
LaunchFit fit_launch_costs(const std::vector<SimulationTrace>& fp32_traces, double fallback_us);

/// fit.json (schema vapr.launch-fit/1) and fit.md of a fit.
std::string launch_fit_json(const LaunchFit& fit, const std::string& command);
std::string launch_fit_markdown(const LaunchFit& fit, const std::string& command);

/// Where the committed fit lives in a repository (`vapr simulate` and the search read it when it exists).
inline std::filesystem::path committed_launch_fit(const std::filesystem::path& repo_root) {
  return repo_root / "reports" / "validation" / "launch" / "fit.json";
}

/// The used classes of a fit.json; throws vapr::ConfigError naming the file and field.
std::map<std::string, double> read_launch_fit(const std::filesystem::path& file);

}  // namespace vapr::gpu_model
