// The model's SM scaling, fitted and validated on SM-restricted runs of the planner (CUDA MPS
// slices of one GPU: the stand-in for smaller GPUs that we cannot rent).
//
// Input: a folder of traces laid out as scripts/gpu/run_model_measurements.sh writes them,
// mps<P>/trial<k>/<env>_<seeds>_<storage>.trace.json[.gz], each trace's source naming the SMs
// the run had ("sms"). A point is one kernel class (kernel name) of one run (env, seeds,
// storage) at one SM count: its time per call, the mean over the trials, with their spread.
//
// The split is fixed before anything is fitted (SliceSplit): test points are those at held-out
// SM counts or in a held-out environment; the fit sees only training points, and only FP32
// ones. Per kernel it picks the issue demand u (traffic_model.h) in 0..1, steps of 0.01, that
// minimises the squared log error of the predicted FP32 time per call at the training SM
// counts; every prediction starts from the FP32 trace of the same run on the whole GPU (the
// largest SM count), trial 1.
//
// At each test point stand the model and two baselines: "no change" (speedup 1.00; kernel time
// as on the whole GPU) and the byte ratio (the class's FP32 tensor bytes over its narrow
// bytes; 1.00 for a class that touches no tensor).
#pragma once

#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "vapr/core/trace.h"
#include "vapr/gpu_model/converter_timing.h"
#include "vapr/gpu_model/device_profile.h"
#include "vapr/gpu_model/traffic_model.h"

namespace vapr::gpu_model {

struct SliceRun {
  std::string file, env, seeds, storage;
  int sms = 0;
  int trial = 0;
  core::Trace trace;
};

/// Reads every mps*/trial*/<...>.trace.json[.gz] under `dir`; throws TraceError naming a file
/// without /source/sms, env, seeds or storage.
std::vector<SliceRun> load_slice_runs(const std::filesystem::path& dir);

struct SliceSplit {
  std::set<int> test_sms;           ///< SM counts held out
  std::set<std::string> test_envs;  ///< environments held out
  bool is_test(int sms, const std::string& env) const { return test_sms.count(sms) || test_envs.count(env); }
};

struct SlicePoint {
  std::string env, seeds, storage, kernel;
  int sms = 0;
  bool test = false;
  double calls = 0;        ///< per trial, of the storage's run
  double measured_us = 0;  ///< per call, mean over trials (this storage)
  double spread = 0;       ///< (max - min) / mean over trials
  int trials = 0;
  double measured_fp32_us = 0;   ///< per call, FP32 at this SM count
  double whole_gpu_fp32_us = 0;  ///< per call, FP32 on the whole GPU (the no-change kernel time)
  double predicted_fp32_us = 0;  ///< per call, the model's FP32 at this SM count
  double predicted_us = 0;       ///< per call, the model's at this storage
  double byte_ratio = 1;         ///< FP32 tensor bytes / stored bytes of the class
  double measured_speedup() const { return measured_fp32_us / measured_us; }
  double predicted_speedup() const { return predicted_fp32_us / predicted_us; }
};

struct SliceFit {
  std::map<std::string, double> issue_demand;    ///< kernel -> u
  std::map<std::string, double> training_error;  ///< kernel -> RMS log error at the best u
  std::map<std::string, int> training_points;    ///< kernel -> points fitted
};

struct SliceValidation {
  SliceSplit split;
  SliceFit fit;
  std::vector<SlicePoint> points;  ///< every storage (FP32 too) at every SM count below the whole GPU
  int whole_gpu_sms = 0;
  std::string device;  ///< the profile the slices are cut from
};

/// Fits on the training points and predicts every point. `device` is the whole GPU's profile;
/// a slice is that profile with its SM count.
SliceValidation validate_slices(const std::vector<SliceRun>& runs, const DeviceProfile& device, const SliceSplit& split,
                                const ModelOptions& options, const ConverterTiming& timing);

/// The fit as JSON (schema vapr.sm-scaling/1: issue_demand per kernel with its source), read
/// back by read_issue_demand for `vapr simulate`.
std::string slice_fit_json(const SliceValidation& v, const std::string& command);
std::map<std::string, double> read_issue_demand(const std::filesystem::path& file);

/// points.csv and the report (slices.md): per test point and in total, the model against the
/// two baselines.
std::string slice_points_csv(const SliceValidation& v);
std::string slice_report_markdown(const SliceValidation& v, const std::string& command);

}  // namespace vapr::gpu_model
