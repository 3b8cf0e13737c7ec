// CUDA launchers of the motion kernels (motion_launchers.h). One warp per seed (or per
// candidate): the body's 32 lanes combine partial sums and maxima with butterfly shuffles,
// so every lane gets the same total without shared memory or block barriers.
#include "vapr/planner/cuda/cuda_check.h"
#include "vapr/planner/motion/motion_launchers.h"

namespace vapr::planner::motion::cuda {
namespace {

constexpr int kBlock = kLanes * kWarpsPerBlock;

struct WarpReduce {
  __device__ float operator()(float v, ReduceOp op) const {
    for (int offset = kLanes / 2; offset > 0; offset /= 2) {
      const float o = __shfl_xor_sync(0xFFFFFFFFu, v, offset);
      v = op == ReduceOp::kSum ? v + o : fmaxf(v, o);
    }
    return v;
  }
};

int warp_blocks(int units) { return (units + kWarpsPerBlock - 1) / kWarpsPerBlock; }
// One warp per unit (a seed, or a seed's line-search candidate).
LaunchShape warp_shape(int units) { return {static_cast<unsigned>(warp_blocks(units)), static_cast<unsigned>(kBlock)}; }

__global__ void __launch_bounds__(kBlock) direction_kernel(LbfgsView v, LineSearch ls) {
  const int b = blockIdx.x * kWarpsPerBlock + threadIdx.x / kLanes;
  if (b >= v.seeds) return;  // whole warps leave together
  lbfgs_direction_body(v, ls, b, threadIdx.x % kLanes, kLanes, WarpReduce{});
}

__global__ void candidates_kernel(LbfgsView v, LineSearch ls, float* __restrict__ q) {
  const size_t total = static_cast<size_t>(v.seeds) * ls.count * v.n;
  for (size_t e = blockIdx.x * static_cast<size_t>(blockDim.x) + threadIdx.x; e < total;
       e += static_cast<size_t>(gridDim.x) * blockDim.x) {
    const int i = static_cast<int>(e % v.n);
    const size_t c = e / v.n;
    q[e] = candidate_value(v, ls, static_cast<int>(c / ls.count), static_cast<int>(c % ls.count), i);
  }
}

__global__ void __launch_bounds__(kBlock)
    smoothness_kernel(SmoothnessParams sp, int candidates, const float* __restrict__ q, float* grad, float* cost) {
  const int c = blockIdx.x * kWarpsPerBlock + threadIdx.x / kLanes;
  if (c >= candidates) return;
  const size_t n = static_cast<size_t>(sp.horizon) * sp.dof;
  smoothness_body(sp, q + c * n, grad + c * n, cost + c, threadIdx.x % kLanes, kLanes, WarpReduce{});
}

__global__ void __launch_bounds__(kBlock) reduce_kernel(LbfgsView v, LineSearch ls, CandidateView cv, ReduceInputs in) {
  const int c = blockIdx.x * kWarpsPerBlock + threadIdx.x / kLanes;
  if (c >= v.seeds * ls.count) return;
  candidate_reduce_body(v, ls, cv, in.cost[0], in.cost[1], in.cost[2], in.extra, in.items_per_candidate, c,
                        threadIdx.x % kLanes, kLanes, WarpReduce{});
}

__global__ void __launch_bounds__(kBlock) select_kernel(LbfgsView v, LineSearch ls, CandidateView cv, bool first) {
  const int b = blockIdx.x * kWarpsPerBlock + threadIdx.x / kLanes;
  if (b >= v.seeds) return;
  line_search_select_body(v, ls, cv, first, b, threadIdx.x % kLanes, kLanes, WarpReduce{});
}

}  // namespace

LaunchShape lbfgs_direction(const LbfgsView& v, const LineSearch& ls, Stream stream) {
  if (v.seeds == 0) return {};
  const LaunchShape shape = warp_shape(v.seeds);
  direction_kernel<<<shape.grid, shape.block, 0, stream>>>(v, ls);
  VAPR_CUDA_CHECK(cudaGetLastError(), "lbfgs_direction");
  return shape;
}

LaunchShape lbfgs_candidates(const LbfgsView& v, const LineSearch& ls, float* q, Stream stream) {
  const size_t total = static_cast<size_t>(v.seeds) * ls.count * v.n;
  if (total == 0) return {};
  const LaunchShape shape{static_cast<unsigned>((total + 255) / 256 < 4096 ? (total + 255) / 256 : 4096), 256u};
  candidates_kernel<<<shape.grid, shape.block, 0, stream>>>(v, ls, q);
  VAPR_CUDA_CHECK(cudaGetLastError(), "lbfgs_candidates");
  return shape;
}

LaunchShape smoothness(const SmoothnessParams& sp, int candidates, const float* q, float* grad, float* cost,
                       Stream stream) {
  if (candidates == 0) return {};
  const LaunchShape shape = warp_shape(candidates);
  smoothness_kernel<<<shape.grid, shape.block, 0, stream>>>(sp, candidates, q, grad, cost);
  VAPR_CUDA_CHECK(cudaGetLastError(), "smoothness");
  return shape;
}

LaunchShape candidate_reduce(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, const ReduceInputs& in,
                             Stream stream) {
  if (v.seeds == 0) return {};
  const LaunchShape shape = warp_shape(v.seeds * ls.count);
  reduce_kernel<<<shape.grid, shape.block, 0, stream>>>(v, ls, cv, in);
  VAPR_CUDA_CHECK(cudaGetLastError(), "candidate_reduce");
  return shape;
}

LaunchShape line_search_select(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, bool first,
                               Stream stream) {
  if (v.seeds == 0) return {};
  const LaunchShape shape = warp_shape(v.seeds);
  select_kernel<<<shape.grid, shape.block, 0, stream>>>(v, ls, cv, first);
  VAPR_CUDA_CHECK(cudaGetLastError(), "line_search_select");
  return shape;
}

}  // namespace vapr::planner::motion::cuda
