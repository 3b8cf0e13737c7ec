// Kernel traces: what the planner did, kernel by kernel, for the memory-traffic model.
//
// Schema `vapr.trace/1` (JSON). One trace is one planner run (a set of problems planned with
// one precision configuration and storage mode on one GPU):
//
// {
//   "schema": "vapr.trace/1",
//   "source": {"gpu": "NVIDIA H100 80GB HBM3", "command": "...", "git_revision": "...",
//              "date": "...", "storage": "fp32|fake-quant|fp16|fp8"},     // free-form strings
//   "precision": { ...a vapr.precision/1 object... },                     // optional
//   "invocations": [
//     {"kernel": "forward_kinematics",      // required, non-empty
//      "phase": "ik",                       // required: ik | geometric | trajopt | other
//      "attempt": 0, "iteration": 3,        // required integers >= 0
//      "repeat": 12,                        // optional (default 1): identical consecutive
//                                           //   invocations folded into one record
//      "loop": [7, 40],                     // optional [id, count]: this record belongs to
//                                           //   loop 7, a run of consecutive records (one
//                                           //   planner iteration) executed 40 times
//      "grid": [x, y, z], "block": [x, y, z],   // optional launch shape
//      "time_us": 14.2,                     // required: mean time of one invocation (>= 0)
//      "time_us_min": 13.9, "time_us_max": 15.0,  // optional spread over the repeats
//      "start_us": 1234.5,                  // optional start of the first repeat
//      "other_read_bytes": 4096, "other_write_bytes": 0,   // optional: non-tensor buffers
//      "dram_bytes": 123456, "l2_hit_rate": 0.71,          // optional: measured by ncu
//      "lbfgs_pairs": 3.4,                  // optional, lbfgs_direction: mean curvature
//                                           //   pairs held per seed (>= 0)
//      "tensors": [                          // the five tensors it touches (may be empty)
//        {"name": "out_spheres", "access": "read|write", "elements": 23600,
//         "bytes": 94400, "nonzero": 0.98}]}
//   ]
// }
//
// Folding is lossless for what the model reads: the kernel order, shapes, tensors and bytes of
// every folded invocation are identical, and time_us (and each tensor's nonzero and the
// lbfgs_pairs, which the byte model does not read) is their mean. A record stands for
// repeat * loop count invocations; in a loop, `iteration` is that of the loop's first pass.
// read_trace() rejects malformed, truncated or inconsistent traces with vapr::TraceError naming
// the file and the JSON position (byte offset for syntax, JSON pointer for content).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vapr/core/tensors.h"

namespace vapr::core {

inline constexpr std::string_view kTraceSchema = "vapr.trace/1";

enum class Phase { kIk, kGeometric, kTrajopt, kOther };
inline constexpr std::array<std::string_view, 4> kPhaseNames = {"ik", "geometric", "trajopt", "other"};

/// The phase a name in kPhaseNames stands for, or nullopt for any other name.
constexpr std::optional<Phase> phase_from_name(std::string_view name) {
  for (size_t i = 0; i < kPhaseNames.size(); ++i)
    if (kPhaseNames[i] == name) return static_cast<Phase>(i);
  return std::nullopt;
}

enum class Access { kRead, kWrite };

struct TensorAccess {
  Tensor tensor = Tensor::kOutSpheres;
  Access access = Access::kRead;
  uint64_t elements = 0;  ///< values (four per sphere row)
  uint64_t bytes = 0;     ///< bytes at the stored format
  double nonzero = 1.0;   ///< fraction of non-zero values, 0..1
};

struct KernelInvocation {
  std::string kernel;
  Phase phase = Phase::kOther;
  uint32_t attempt = 0;
  uint32_t iteration = 0;
  uint32_t repeat = 1;
  uint32_t loop_id = 0;                      ///< 0: not in a loop
  uint32_t loop_count = 1;                   ///< executions of the loop this record belongs to
  std::array<uint32_t, 3> grid = {0, 0, 0};  ///< 0: not recorded
  std::array<uint32_t, 3> block = {0, 0, 0};
  double time_us = 0;
  std::optional<double> time_us_min, time_us_max, start_us;
  uint64_t other_read_bytes = 0;
  uint64_t other_write_bytes = 0;
  std::optional<uint64_t> dram_bytes;
  std::optional<double> l2_hit_rate;
  /// lbfgs_direction only, in captured traces: the curvature pairs each seed held for the
  /// two-loop recursion, averaged over the seeds (0..history; over the repeats when folded).
  /// The call's cost follows it, and a narrow configuration changes it.
  std::optional<double> lbfgs_pairs;
  std::vector<TensorAccess> tensors;

  /// Bytes of the five tensors one invocation reads and writes.
  uint64_t tensor_bytes() const;
  /// Invocations this record stands for: repeat * loop_count.
  uint64_t count() const { return uint64_t{repeat} * loop_count; }
};

struct Trace {
  std::string source_json = "{}";  ///< the "source" object, kept as JSON text
  std::string precision_json;      ///< the "precision" object, or empty
  std::vector<KernelInvocation> invocations;

  /// A string field of "source" ("gpu", "storage", ...), or "" when absent.
  std::string source_field(std::string_view key) const;
  /// The same, numbers as written too (captures write seed and SM counts either way); ""
  /// when absent or null.
  std::string source_text(std::string_view key) const;
};

/// Parses trace JSON text; `source` names it in errors. Throws TraceError.
Trace parse_trace(std::string_view text, std::string_view source);
/// Reads a trace file (.trace.json, or .trace.json.gz through zlib). Throws TraceError.
Trace read_trace(const std::filesystem::path& path);
/// Whether a file's name is a trace's: *.trace.json or *.trace.json.gz.
bool is_trace_file_name(const std::filesystem::path& path);
/// Serialises a trace (schema vapr.trace/1), one invocation per line for diff-friendly files.
std::string trace_to_json(const Trace& trace);

/// Folds runs of consecutive invocations that differ only in iteration and time into one
/// record with `repeat` (time_us becomes their mean, min/max kept). Lossless for the model.
Trace fold_repeats(const Trace& trace);

/// Folds consecutive planner iterations (records sharing phase, attempt and iteration) whose
/// kernel sequences do the same work into loops, after fold_repeats. Lossless for the model.
Trace fold_iterations(const Trace& trace);

/// One run of calls doing the same work, as a backend issues them: what two traces of the same
/// plan must share whatever the device (no times, launch shapes, stored bytes or non-zeros).
struct WorkStep {
  struct Tensor {
    core::Tensor tensor;
    Access access;
    uint64_t elements;
  };
  std::string kernel;
  Phase phase = Phase::kOther;
  uint32_t attempt = 0;
  std::vector<Tensor> tensors;
  uint64_t other_read_bytes = 0, other_write_bytes = 0;
  uint64_t calls = 0;

  bool same_work(const WorkStep& other) const;  ///< all but `calls`
};

/// The trace's calls in issue order (repeats and loops expanded), consecutive steps of the
/// same work merged.
std::vector<WorkStep> work_sequence(const Trace& trace);
/// Where two traces' work sequences first differ ("step N: <a> | <b>"), or nullopt when they
/// issue the same kernels on the same sizes in the same order (the CPU backend against a GPU).
std::optional<std::string> first_work_difference(const Trace& a, const Trace& b);

/// The trace as Chrome/Perfetto trace-event JSON (open in ui.perfetto.dev or chrome://tracing):
/// one complete event per invocation record, one track per phase, laid end to end in record
/// order where start_us is absent.
std::string trace_to_perfetto(const Trace& trace);

}  // namespace vapr::core
