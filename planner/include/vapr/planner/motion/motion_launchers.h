// Launchers of the motion kernels (L-BFGS direction, line-search candidates, candidate
// reduction, line-search selection, smoothness): a CPU twin running each body with one
// worker per seed, and a CUDA launcher running it with one warp per seed (32 lanes, shuffle
// reductions). Both take pointers into the backend's memory; CUDA launchers are asynchronous
// on `stream` and check the launch naming the kernel.
#pragma once

#include "vapr/planner/kernels/args.h"
#include "vapr/planner/motion/kernels/lbfgs.h"
#include "vapr/planner/motion/kernels/smoothness.h"

struct CUstream_st;

namespace vapr::planner::motion {

/// The item costs a candidate's total sums (nullptr entries are skipped) and an extra
/// per-candidate cost (smoothness; nullptr for none).
struct ReduceInputs {
  const float* cost[3] = {nullptr, nullptr, nullptr};
  const float* extra = nullptr;
  int items_per_candidate = 1;
};

namespace cpu {
void lbfgs_direction(const LbfgsView& v, const LineSearch& ls);
void lbfgs_candidates(const LbfgsView& v, const LineSearch& ls, float* q);
void smoothness(const SmoothnessParams& sp, int candidates, const float* q, float* grad, float* cost);
void candidate_reduce(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, const ReduceInputs& in);
void line_search_select(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, bool first);
}  // namespace cpu

namespace cuda {
using Stream = CUstream_st*;
inline constexpr int kLanes = 32;  ///< workers per seed: one warp
inline constexpr int kWarpsPerBlock = 4;
LaunchShape lbfgs_direction(const LbfgsView& v, const LineSearch& ls, Stream stream);
LaunchShape lbfgs_candidates(const LbfgsView& v, const LineSearch& ls, float* q, Stream stream);
LaunchShape smoothness(const SmoothnessParams& sp, int candidates, const float* q, float* grad, float* cost,
                       Stream stream);
LaunchShape candidate_reduce(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, const ReduceInputs& in,
                             Stream stream);
LaunchShape line_search_select(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, bool first,
                               Stream stream);
}  // namespace cuda

}  // namespace vapr::planner::motion
