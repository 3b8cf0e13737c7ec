// CPU launchers of the motion kernels (motion_launchers.h): one worker per seed, so every
// reduction is a plain sequential sum.
#include "vapr/planner/motion/motion_launchers.h"

namespace vapr::planner::motion::cpu {
namespace {
struct Identity {
  float operator()(float v, ReduceOp) const { return v; }
};
}  // namespace

void lbfgs_direction(const LbfgsView& v, const LineSearch& ls) {
  for (int b = 0; b < v.seeds; ++b) lbfgs_direction_body(v, ls, b, 0, 1, Identity{});
}

void lbfgs_candidates(const LbfgsView& v, const LineSearch& ls, float* q) {
  for (int b = 0; b < v.seeds; ++b)
    for (int l = 0; l < ls.count; ++l)
      for (int i = 0; i < v.n; ++i)
        q[(static_cast<size_t>(b) * ls.count + l) * v.n + i] = candidate_value(v, ls, b, l, i);
}

void smoothness(const SmoothnessParams& sp, int candidates, const float* q, float* grad, float* cost) {
  const size_t n = static_cast<size_t>(sp.horizon) * sp.dof;
  for (int c = 0; c < candidates; ++c) smoothness_body(sp, q + c * n, grad + c * n, cost + c, 0, 1, Identity{});
}

void candidate_reduce(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, const ReduceInputs& in) {
  for (int c = 0; c < v.seeds * ls.count; ++c)
    candidate_reduce_body(v, ls, cv, in.cost[0], in.cost[1], in.cost[2], in.extra, in.items_per_candidate, c, 0, 1,
                          Identity{});
}

void line_search_select(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, bool first) {
  for (int b = 0; b < v.seeds; ++b) line_search_select_body(v, ls, cv, first, b, 0, 1, Identity{});
}

}  // namespace vapr::planner::motion::cpu
