// The planner's work under a configuration, measured rather than modelled: its kernel calls
// (counted on any backend, motion::Profile) weighted by the FP32 time per call that a GPU
// measured for the same kernel in the same phase, from an FP32 trace of the environment
// (traces/h100/<env>_<seeds>_fp32.trace.json). A narrow configuration that makes the planner
// run more attempts, optimisations or graph searches costs more work; the search's work
// constraint compares it with FP32's on the same problems (evaluator.h Requirement).
//
// Weights are means over the trace's calls of a (phase, kernel), so calls of other sizes in
// the same phase (the chunked feasibility checks) share one weight; a kernel the trace never
// ran in a phase takes its mean over the other phases.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <utility>

#include "vapr/planner/motion/motion_backend.h"

namespace vapr::planner::search {

class WorkWeights {
 public:
  /// Throws ConfigError naming the file when it cannot be read or holds no timed call.
  static WorkWeights from_trace_file(const std::filesystem::path& file);
  /// The FP32 work of a plan's calls, us; throws ConfigError naming a kernel the trace never ran.
  double work_us(const motion::Profile& profile) const;
  const std::string& source() const { return source_; }  ///< the file and its content hash

 private:
  std::map<std::pair<std::string, std::string>, double> per_call_;  ///< (phase, kernel) -> us
  std::map<std::string, double> per_kernel_;                        ///< kernel -> us, all phases
  std::string source_;
};

}  // namespace vapr::planner::search
