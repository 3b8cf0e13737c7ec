// Samples of the five tensors from a real planner run, with the backend's fake-quant outputs
// for every catalog format: the data `vapr rtl-verify --replay` feeds through the Verilated
// RTL units, so that the GPU's emulation is checked against the RTL on values the planner
// actually produces (traces/README.md, "Tensor dumps").
//
// While trace capture runs, sample() keeps the first `values` values of each tensor a cost
// kernel writes at the first L-BFGS step (iteration 1) of attempt 0 of the IK and trajectory
// phases, once per (phase, tensor), when the tensor is stored as plain FP32. write() stores
//   DIR/inputs.f32        the samples, FP32 little-endian, one after another
//   DIR/<FORMAT>.f32      the backend's fake-quant output bits of every input, per catalog format
//   DIR/manifest.json     schema vapr.tensor-dump/1: device, segments {phase, tensor, kernel,
//                         offset, count}, formats {name, file, format (canonical name)}
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "vapr/planner/motion/motion_backend.h"

namespace vapr::planner::motion {

inline constexpr std::string_view kTensorDumpSchema = "vapr.tensor-dump/1";

/// A manifest as rtl-replay reads it: every field checked, each file a plain name inside the
/// dump's folder.
struct TensorDumpManifest {
  struct Segment {
    std::string phase, tensor;
    uint64_t count = 0;
  };
  struct Format {
    std::string name, format, file;  ///< label, canonical format name, codes' file
  };
  std::string device;
  uint64_t values = 0;  ///< FP32 values in `inputs` and in every format's file
  std::string inputs;
  std::vector<Segment> segments;
  std::vector<Format> formats;  ///< not empty
};

/// Checks a parsed vapr.tensor-dump/1 manifest; throws ConfigError naming `file` and the field
/// (JSON pointer). Format names are not parsed here (the reader of each decides).
TensorDumpManifest parse_tensor_dump_manifest(const nlohmann::json& manifest, const std::string& file);

class TensorDump {
 public:
  TensorDump(KernelBackend& backend, int values_per_sample);

  void sample(const core::KernelInvocation& call, const KernelContext& ctx, core::Tensor tensor);
  /// Runs the backend's fake quantisation of every sample through every catalog format and
  /// writes the files (each atomically). Throws vapr::Error when nothing was sampled.
  void write(const std::filesystem::path& dir, const std::string& device) const;
  size_t segments() const { return segments_.size(); }

 private:
  struct Segment {
    std::string phase, tensor, kernel;
    size_t offset = 0, count = 0;
  };
  KernelBackend& backend_;
  int values_;
  std::vector<Segment> segments_;
  std::vector<uint32_t> inputs_;
};

}  // namespace vapr::planner::motion
