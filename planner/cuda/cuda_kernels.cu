// CUDA launchers of the planner kernels (declared in cuda_kernels.h). The kernels here only
// stage data and index threads; every computation is a body from planner/kernels/.
#include <algorithm>

#include "vapr/planner/cuda/cuda_check.h"
#include "vapr/planner/cuda/cuda_kernels.h"
#include "vapr/planner/kernels/collision.h"
#include "vapr/planner/kernels/costs.h"
#include "vapr/planner/kernels/kinematics.h"
#include "vapr/planner/kernels/quant_check.h"

namespace vapr::planner::cuda {
namespace {

using core::Tensor;

/// Raw shared storage for types with default member initialisers (not allowed in __shared__).
template <class T, int N>
struct SharedArray {
  alignas(16) unsigned char bytes[sizeof(T) * N];
  __device__ T& operator[](int i) { return reinterpret_cast<T*>(bytes)[i]; }
  __device__ T* data() { return reinterpret_cast<T*>(bytes); }
};

constexpr int kItemThreads = kItemsPerBlock * kSphereSlots;

int item_blocks(const KernelContext& ctx) { return (ctx.items() + kItemsPerBlock - 1) / kItemsPerBlock; }

__global__ void __launch_bounds__(kItemThreads)
    fk_kernel(KernelContext ctx, const float* __restrict__ q, Transform* __restrict__ poses) {
  __shared__ SharedArray<Transform, kItemsPerBlock * kMaxPoseSlots> frames;
  const KinematicModel& m = *ctx.model.ptr;
  const int local = threadIdx.x / kSphereSlots, s = threadIdx.x % kSphereSlots;
  const int first = blockIdx.x * kItemsPerBlock;
  const int item = first + local;
  const int slots = ctx.model.dof + 1;
  const bool valid = item < ctx.items();
  if (valid && s == 0) {
    float qi[kMaxDof];
    for (int j = 0; j < ctx.model.dof; ++j) {
      qi[j] = q[static_cast<size_t>(item) * ctx.model.dof + j];
      if (!isfinite(qi[j]) && ctx.status != nullptr) atomicOr(ctx.status, kStatusNonFiniteJoint);
    }
    fk_frames(m, qi, &frames[local * kMaxPoseSlots]);
  }
  __syncthreads();
  if (valid && s < ctx.model.spheres)
    store_row(ctx.plan, Tensor::kOutSpheres, ctx.tensors[Tensor::kOutSpheres], item / ctx.horizon,
              (item % ctx.horizon) * ctx.model.spheres + s, fk_sphere_row(m, &frames[local * kMaxPoseSlots], s),
              ctx.step);
  // Poses of the block's items are contiguous: copy them out float by float, coalesced.
  const int n_items = min(kItemsPerBlock, ctx.items() - first);
  const int floats_per_item = slots * 12;
  float* out = reinterpret_cast<float*>(poses + static_cast<size_t>(first) * slots);
  for (int f = threadIdx.x; f < n_items * floats_per_item; f += blockDim.x) {
    const int it = f / floats_per_item, k = f % floats_per_item;
    const float* src = reinterpret_cast<const float*>(&frames[it * kMaxPoseSlots]);
    out[f] = src[k];
  }
}

__global__ void __launch_bounds__(kRowThreads) world_kernel(KernelContext ctx, WorldView world, CollisionParams p) {
  __shared__ SharedArray<Obb, kMaxObstacles> boxes;
  for (int i = threadIdx.x; i < world.count; i += blockDim.x) boxes[i] = world.boxes[i];
  __syncthreads();
  const int S = ctx.model.spheres, rows = ctx.horizon * S;
  const int64_t idx = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (idx >= static_cast<int64_t>(ctx.batch) * rows) return;
  const int b = static_cast<int>(idx / rows), r = static_cast<int>(idx % rows);
  const Row4 sphere = load_row(ctx.plan, Tensor::kOutSpheres, ctx.tensors[Tensor::kOutSpheres], b, r);
  store_row(ctx.plan, Tensor::kClosestPt, ctx.tensors[Tensor::kClosestPt], b, r,
            world_collision_row(*ctx.model.ptr, boxes.data(), world.count, p, r % S, sphere), ctx.step);
}

__global__ void __launch_bounds__(kRowThreads) swept_kernel(KernelContext ctx, WorldView world, CollisionParams p) {
  __shared__ SharedArray<Obb, kMaxObstacles> boxes;
  for (int i = threadIdx.x; i < world.count; i += blockDim.x) boxes[i] = world.boxes[i];
  __syncthreads();
  const int S = ctx.model.spheres, H = ctx.horizon, rows = H * S;
  const int64_t idx = static_cast<int64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (idx >= static_cast<int64_t>(ctx.batch) * rows) return;
  const int b = static_cast<int>(idx / rows), r = static_cast<int>(idx % rows);
  const int h = r / S, s = r % S;
  const void* in = ctx.tensors[Tensor::kOutSpheres];
  const Row4 cur = load_row(ctx.plan, Tensor::kOutSpheres, in, b, r);
  const Row4 prev = h > 0 ? load_row(ctx.plan, Tensor::kOutSpheres, in, b, r - S) : cur;
  const Row4 next = h + 1 < H ? load_row(ctx.plan, Tensor::kOutSpheres, in, b, r + S) : cur;
  store_row(ctx.plan, Tensor::kClosestPtSwept, ctx.tensors[Tensor::kClosestPtSwept], b, r,
            swept_collision_row(*ctx.model.ptr, boxes.data(), world.count, p, s, h, H, prev, cur, next), ctx.step);
}

__global__ void __launch_bounds__(kItemThreads) self_kernel(KernelContext ctx, SelfCollisionParams p) {
  __shared__ SharedArray<Row4, kItemsPerBlock * kSphereSlots> spheres;
  const int local = threadIdx.x / kSphereSlots, s = threadIdx.x % kSphereSlots;
  const int item = blockIdx.x * kItemsPerBlock + local;
  const int S = ctx.model.spheres;
  const bool valid = item < ctx.items() && s < S;
  const int b = item / ctx.horizon, row = (item % ctx.horizon) * S + s;
  if (valid) spheres[threadIdx.x] = load_row(ctx.plan, Tensor::kOutSpheres, ctx.tensors[Tensor::kOutSpheres], b, row);
  __syncthreads();
  if (valid)
    store_row(ctx.plan, Tensor::kOutVec, ctx.tensors[Tensor::kOutVec], b, row,
              self_collision_row(*ctx.model.ptr, p, &spheres[local * kSphereSlots], s), ctx.step);
}

__global__ void __launch_bounds__(kItemThreads)
    gradient_sum_kernel(KernelContext ctx, Tensor world, float* __restrict__ sphere_cost) {
  __shared__ float world_cost[kItemsPerBlock * kSphereSlots];
  __shared__ float self_cost[kItemsPerBlock * kSphereSlots];
  const int local = threadIdx.x / kSphereSlots, s = threadIdx.x % kSphereSlots;
  const int item = blockIdx.x * kItemsPerBlock + local;
  const int S = ctx.model.spheres;
  const bool valid = item < ctx.items();
  if (valid && s < S) {
    const int b = item / ctx.horizon, row = (item % ctx.horizon) * S + s;
    const Row4 w = load_row(ctx.plan, world, ctx.tensors[world], b, row);
    const Row4 v = load_row(ctx.plan, Tensor::kOutVec, ctx.tensors[Tensor::kOutVec], b, row);
    store_row(ctx.plan, Tensor::kGradOutSpheres, ctx.tensors[Tensor::kGradOutSpheres], b, row, gradient_sum_row(w, v),
              ctx.step);
    world_cost[threadIdx.x] = w.w;
    self_cost[threadIdx.x] = v.w;
  }
  __syncthreads();
  if (valid && s == 0 && sphere_cost != nullptr) {
    float cost = 0.f;  // index order, as the CPU backend adds
    for (int k = 0; k < S; ++k) {
      cost += world_cost[threadIdx.x + k];
      cost += self_cost[threadIdx.x + k];
    }
    sphere_cost[item] = cost;
  }
}

__global__ void pose_kernel(KernelContext ctx, const Transform* __restrict__ poses, PoseParams p,
                            float* __restrict__ cost, float* __restrict__ grad) {
  const int item = blockIdx.x * blockDim.x + threadIdx.x;
  if (item >= ctx.items()) return;
  float g[6] = {0.f, 0.f, 0.f, 0.f, 0.f, 0.f};
  float c = 0.f;
  if (!p.last_step_only || item % ctx.horizon == ctx.horizon - 1) {
    const int dof = ctx.model.dof;
    const Transform ee = poses[static_cast<size_t>(item) * (dof + 1) + dof];
    c = planner::pose_cost(p, ee, g);
  }
  cost[item] = c;
  for (int i = 0; i < 6; ++i) grad[static_cast<size_t>(item) * 6 + i] = g[i];
}

__global__ void limit_kernel(KernelContext ctx, const float* __restrict__ q, LimitParams p, float* __restrict__ cost,
                             float* __restrict__ grad_q) {
  const int item = blockIdx.x * blockDim.x + threadIdx.x;
  if (item >= ctx.items()) return;
  const KinematicModel& m = *ctx.model.ptr;
  float c = 0.f;
  for (int j = 0; j < ctx.model.dof; ++j) {
    const size_t i = static_cast<size_t>(item) * ctx.model.dof + j;
    c += planner::limit_cost(m, p, j, q[i], &grad_q[i]);
  }
  cost[item] = c;
}

__global__ void __launch_bounds__(kItemThreads)
    backward_kernel(KernelContext ctx, const Transform* __restrict__ poses, const float* __restrict__ pose_grad,
                    float* __restrict__ grad_q, bool accumulate) {
  __shared__ SharedArray<Transform, kItemsPerBlock * kMaxPoseSlots> frames;
  __shared__ float terms[kItemsPerBlock * kSphereSlots][6];
  __shared__ uint8_t active[kItemsPerBlock * kSphereSlots];
  const KinematicModel& m = *ctx.model.ptr;
  const int local = threadIdx.x / kSphereSlots, s = threadIdx.x % kSphereSlots;
  const int first = blockIdx.x * kItemsPerBlock;
  const int item = first + local;
  const int slots = ctx.model.dof + 1, S = ctx.model.spheres;
  const int n_items = min(kItemsPerBlock, ctx.items() - first);
  const int floats_per_item = slots * 12;
  const float* src = reinterpret_cast<const float*>(poses + static_cast<size_t>(first) * slots);
  for (int f = threadIdx.x; f < n_items * floats_per_item; f += blockDim.x) {
    const int it = f / floats_per_item, k = f % floats_per_item;
    reinterpret_cast<float*>(&frames[it * kMaxPoseSlots])[k] = src[f];
  }
  __syncthreads();
  const bool valid = item < ctx.items();
  active[threadIdx.x] = 0;
  if (valid && s < S) {
    const Row4 g = load_row(ctx.plan, Tensor::kGradOutSpheres, ctx.tensors[Tensor::kGradOutSpheres], item / ctx.horizon,
                            (item % ctx.horizon) * S + s);
    active[threadIdx.x] = bk_sphere_terms(m, &frames[local * kMaxPoseSlots], s, g, terms[threadIdx.x]) ? 1 : 0;
  }
  __syncthreads();
  if (valid && s < ctx.model.dof) {
    const float* pg = pose_grad != nullptr ? pose_grad + static_cast<size_t>(item) * 6 : nullptr;
    const float g = bk_joint_gradient(m, &frames[local * kMaxPoseSlots], &terms[local * kSphereSlots],
                                      &active[local * kSphereSlots], pg, s);
    float& out = grad_q[static_cast<size_t>(item) * ctx.model.dof + s];
    out = accumulate ? out + g : g;
  }
}

__global__ void fake_quantize_kernel(const uint32_t* __restrict__ in, uint32_t* __restrict__ out, size_t count,
                                     core::FpFormat format) {
  const size_t i = static_cast<size_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  if (i < count) out[i] = quant_check_output(in[i], format);
}

__global__ void checksum_kernel(uint64_t count, int shift, uint64_t chunk, core::FpFormat format, uint64_t* sums) {
  const uint64_t begin = static_cast<uint64_t>(blockIdx.x) * chunk;
  uint64_t acc = 0;
  for (uint64_t i = begin + threadIdx.x; i < begin + chunk && i < count; i += blockDim.x)
    acc += quant_check_term(i, quant_check_output(quant_check_input(i, shift), format));
  for (int offset = 16; offset > 0; offset /= 2) acc += __shfl_down_sync(0xFFFFFFFFu, acc, offset);
  if ((threadIdx.x & 31) == 0) atomicAdd(reinterpret_cast<unsigned long long*>(&sums[blockIdx.x]), acc);
}

__global__ void storage_kernel(const float* __restrict__ in, float* __restrict__ out, int rows, PrecisionPlan plan,
                               void* scratch) {
  const int r = blockIdx.x * blockDim.x + threadIdx.x;
  if (r >= rows) return;
  const Row4 v{in[4 * r], in[4 * r + 1], in[4 * r + 2], in[4 * r + 3]};
  store_row(plan, Tensor::kOutSpheres, scratch, 0, r, v, 0);
  const Row4 back = load_row(plan, Tensor::kOutSpheres, scratch, 0, r);
  out[4 * r] = back.x;
  out[4 * r + 1] = back.y;
  out[4 * r + 2] = back.z;
  out[4 * r + 3] = back.w;
}

unsigned grid_for(int64_t threads, int block) { return static_cast<unsigned>((threads + block - 1) / block); }

// Launch shapes, computed once per launch and returned to the caller (trace capture).
LaunchShape item_shape(const KernelContext& ctx) {
  return {static_cast<unsigned>(item_blocks(ctx)), static_cast<unsigned>(kItemThreads)};
}
LaunchShape threads_shape(int64_t threads, int block) {
  return {grid_for(threads, block), static_cast<unsigned>(block)};
}

// The block pass (storage.h): one thread per block, one launch per batch slice whose codec of
// `t` is block-scaled, queued behind the producer on its stream; NVFP4 first reduces the
// slice's largest finite magnitude into ctx.block_amax (a magnitude's FP32 bits order like the
// magnitude, so an integer max). Its time counts in the producer's (the trace times the
// launcher call).
constexpr int kAmaxBlocks = 256;

__global__ void slice_amax_kernel(PrecisionPlan plan, Tensor t, void* base, int batch, int k, uint32_t* amax) {
  const uint64_t count = slice_values(plan, t, batch, k);
  const float* v = slice_data(plan, t, base, k);
  uint32_t m = 0;
  for (uint64_t i = static_cast<uint64_t>(blockIdx.x) * blockDim.x + threadIdx.x; i < count;
       i += static_cast<uint64_t>(gridDim.x) * blockDim.x) {
    const uint32_t magnitude = __float_as_uint(v[i]) & 0x7FFFFFFFu;
    if (magnitude < 0x7F800000u && magnitude > m) m = magnitude;
  }
  m = __reduce_max_sync(0xFFFFFFFFu, m);
  if ((threadIdx.x & 31) == 0) atomicMax(amax, m);
}

__global__ void block_pass_kernel(PrecisionPlan plan, Tensor t, void* base, int batch, int k, uint64_t blocks,
                                  const uint32_t* amax) {
  const uint64_t i = static_cast<uint64_t>(blockIdx.x) * blockDim.x + threadIdx.x;
  const float tensor_scale = amax != nullptr ? core::nvfp4_tensor_scale_from_amax(__uint_as_float(*amax)) : 1.0f;
  if (i < blocks) block_round_trip(plan, t, base, batch, k, i, tensor_scale);
}

void block_pass(const KernelContext& ctx, Tensor t, Stream stream) {
  for (int k = 0; k < ctx.plan.slice_count; ++k) {
    const uint64_t blocks = slice_block_count(ctx.plan, t, ctx.batch, k);
    if (blocks == 0) continue;
    uint32_t* amax = nullptr;
    if (ctx.plan.codec[k][static_cast<int>(t)].tensor_scale) {
      amax = ctx.block_amax + k * kTensors + static_cast<int>(t);
      VAPR_CUDA_CHECK(cudaMemsetAsync(amax, 0, sizeof(uint32_t), stream), "cudaMemsetAsync");
      const uint64_t values = slice_values(ctx.plan, t, ctx.batch, k);
      const unsigned grid = std::min<unsigned>(kAmaxBlocks, grid_for(static_cast<int64_t>(values), 256));
      slice_amax_kernel<<<grid, 256, 0, stream>>>(ctx.plan, t, ctx.tensors[t], ctx.batch, k, amax);
      VAPR_CUDA_CHECK(cudaGetLastError(), "slice_amax_kernel");
    }
    block_pass_kernel<<<grid_for(static_cast<int64_t>(blocks), 128), 128, 0, stream>>>(ctx.plan, t, ctx.tensors[t],
                                                                                       ctx.batch, k, blocks, amax);
    VAPR_CUDA_CHECK(cudaGetLastError(), "block_pass_kernel");
  }
}

}  // namespace

LaunchShape forward_kinematics(const KernelContext& ctx, const float* q, Transform* poses, Stream stream) {
  if (ctx.items() == 0) return {};
  const LaunchShape shape = item_shape(ctx);
  fk_kernel<<<shape.grid, shape.block, 0, stream>>>(ctx, q, poses);
  VAPR_CUDA_CHECK(cudaGetLastError(), "fk_kernel");
  block_pass(ctx, Tensor::kOutSpheres, stream);
  return shape;
}

LaunchShape world_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p, Stream stream) {
  const int64_t rows = static_cast<int64_t>(ctx.items()) * ctx.model.spheres;
  if (rows == 0) return {};
  const LaunchShape shape = threads_shape(rows, kRowThreads);
  world_kernel<<<shape.grid, shape.block, 0, stream>>>(ctx, world, p);
  VAPR_CUDA_CHECK(cudaGetLastError(), "world_kernel");
  block_pass(ctx, Tensor::kClosestPt, stream);
  return shape;
}

LaunchShape swept_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p, Stream stream) {
  const int64_t rows = static_cast<int64_t>(ctx.items()) * ctx.model.spheres;
  if (rows == 0) return {};
  const LaunchShape shape = threads_shape(rows, kRowThreads);
  swept_kernel<<<shape.grid, shape.block, 0, stream>>>(ctx, world, p);
  VAPR_CUDA_CHECK(cudaGetLastError(), "swept_kernel");
  block_pass(ctx, Tensor::kClosestPtSwept, stream);
  return shape;
}

LaunchShape self_collision(const KernelContext& ctx, const SelfCollisionParams& p, Stream stream) {
  if (ctx.items() == 0) return {};
  const LaunchShape shape = item_shape(ctx);
  self_kernel<<<shape.grid, shape.block, 0, stream>>>(ctx, p);
  VAPR_CUDA_CHECK(cudaGetLastError(), "self_kernel");
  block_pass(ctx, Tensor::kOutVec, stream);
  return shape;
}

LaunchShape gradient_sum(const KernelContext& ctx, Tensor world, float* sphere_cost, Stream stream) {
  if (ctx.items() == 0) return {};
  const LaunchShape shape = item_shape(ctx);
  gradient_sum_kernel<<<shape.grid, shape.block, 0, stream>>>(ctx, world, sphere_cost);
  VAPR_CUDA_CHECK(cudaGetLastError(), "gradient_sum_kernel");
  block_pass(ctx, Tensor::kGradOutSpheres, stream);
  return shape;
}

LaunchShape pose_cost(const KernelContext& ctx, const Transform* poses, const PoseParams& p, float* cost, float* grad,
                      Stream stream) {
  if (ctx.items() == 0) return {};
  const LaunchShape shape = threads_shape(ctx.items(), 128);
  pose_kernel<<<shape.grid, shape.block, 0, stream>>>(ctx, poses, p, cost, grad);
  VAPR_CUDA_CHECK(cudaGetLastError(), "pose_kernel");
  return shape;
}

LaunchShape limit_cost(const KernelContext& ctx, const float* q, const LimitParams& p, float* cost, float* grad_q,
                       Stream stream) {
  if (ctx.items() == 0) return {};
  const LaunchShape shape = threads_shape(ctx.items(), 128);
  limit_kernel<<<shape.grid, shape.block, 0, stream>>>(ctx, q, p, cost, grad_q);
  VAPR_CUDA_CHECK(cudaGetLastError(), "limit_kernel");
  return shape;
}

LaunchShape backward_kinematics(const KernelContext& ctx, const Transform* poses, const float* pose_grad, float* grad_q,
                                bool accumulate, Stream stream) {
  if (ctx.items() == 0) return {};
  const LaunchShape shape = item_shape(ctx);
  backward_kernel<<<shape.grid, shape.block, 0, stream>>>(ctx, poses, pose_grad, grad_q, accumulate);
  VAPR_CUDA_CHECK(cudaGetLastError(), "backward_kernel");
  return shape;
}

void fake_quantize_bits(const uint32_t* in, uint32_t* out, size_t count, core::FpFormat format, Stream stream) {
  if (count == 0) return;
  fake_quantize_kernel<<<grid_for(static_cast<int64_t>(count), 256), 256, 0, stream>>>(in, out, count, format);
  VAPR_CUDA_CHECK(cudaGetLastError(), "fake_quantize_kernel");
}

void fake_quantize_checksums(uint64_t count, int shift, uint64_t chunk, core::FpFormat format, uint64_t* sums,
                             Stream stream) {
  const uint64_t chunks = (count + chunk - 1) / chunk;
  if (chunks == 0) return;
  VAPR_CUDA_CHECK(cudaMemsetAsync(sums, 0, chunks * sizeof(uint64_t), stream), "checksum_kernel (memset)");
  checksum_kernel<<<static_cast<unsigned>(chunks), 256, 0, stream>>>(count, shift, chunk, format, sums);
  VAPR_CUDA_CHECK(cudaGetLastError(), "checksum_kernel");
}

void storage_round_trip(const float* in, float* out, int rows, Storage storage, Stream stream) {
  if (rows == 0) return;
  PrecisionPlan plan;
  plan.slice_count = 1;
  plan.batch_per_slice = 1;
  plan.rows_per_batch[0] = rows;
  plan.codec[0][0] = {storage, native_format(storage)};
  void* scratch = nullptr;
  VAPR_CUDA_CHECK(cudaMallocAsync(&scratch, static_cast<size_t>(rows) * 16, stream), "storage_kernel (alloc)");
  storage_kernel<<<grid_for(rows, 256), 256, 0, stream>>>(in, out, rows, plan, scratch);
  VAPR_CUDA_CHECK(cudaGetLastError(), "storage_kernel");
  VAPR_CUDA_CHECK(cudaFreeAsync(scratch, stream), "storage_kernel (free)");
}

namespace {

__global__ void count_nonzero_kernel(const unsigned char* data, uint64_t values, int bytes_per_value,
                                     unsigned long long* count) {
  unsigned long long local = 0;
  for (uint64_t i = blockIdx.x * static_cast<uint64_t>(blockDim.x) + threadIdx.x; i < values;
       i += static_cast<uint64_t>(gridDim.x) * blockDim.x) {
    const unsigned char* v = data + i * bytes_per_value;
    unsigned any = v[bytes_per_value - 1] & 0x7fu;
    for (int b = 0; b + 1 < bytes_per_value; ++b) any |= v[b];
    local += any != 0;
  }
  atomicAdd(count, local);
}

}  // namespace

uint64_t count_nonzero_values(const void* data, uint64_t values, int bytes_per_value, Stream stream) {
  if (values == 0) return 0;
  unsigned long long* count = nullptr;
  VAPR_CUDA_CHECK(cudaMallocAsync(&count, sizeof(*count), stream), "count_nonzero (alloc)");
  VAPR_CUDA_CHECK(cudaMemsetAsync(count, 0, sizeof(*count), stream), "count_nonzero (memset)");
  const unsigned blocks = grid_for(static_cast<int64_t>(values < (1u << 20) ? values : (1u << 20)), 256);
  count_nonzero_kernel<<<blocks, 256, 0, stream>>>(static_cast<const unsigned char*>(data), values, bytes_per_value,
                                                   count);
  VAPR_CUDA_CHECK(cudaGetLastError(), "count_nonzero_kernel");
  unsigned long long host = 0;
  VAPR_CUDA_CHECK(cudaMemcpyAsync(&host, count, sizeof(host), cudaMemcpyDeviceToHost, stream), "count_nonzero (copy)");
  VAPR_CUDA_CHECK(cudaFreeAsync(count, stream), "count_nonzero (free)");
  VAPR_CUDA_CHECK(cudaStreamSynchronize(stream), "count_nonzero (sync)");
  return host;
}

}  // namespace vapr::planner::cuda
