// CUDA launchers of the planner kernels. Each runs the same body as its CPU twin
// (vapr/planner/cpu/cpu_kernels.h) on device memory, asynchronously on `stream`, and checks the
// launch with VAPR_CUDA_CHECK naming the kernel.
//
// Launch shapes: per-item kernels (FK, self-collision, gradient sum, backward) use blocks of
// kItemsPerBlock (b, h) items x 64 sphere slots, staging an item's frames or spheres in
// shared memory so that every tensor row is read and written by consecutive threads;
// row-wise kernels (world and swept collision) use one thread per row with the boxes in
// shared memory; pose and limit costs use one thread per item.
#pragma once

#include "vapr/planner/kernels/args.h"

struct CUstream_st;

namespace vapr::planner::cuda {

inline constexpr int kItemsPerBlock = 4;
inline constexpr int kSphereSlots = 64;
inline constexpr int kRowThreads = 256;

using Stream = CUstream_st*;

LaunchShape forward_kinematics(const KernelContext& ctx, const float* q, Transform* poses, Stream stream);
LaunchShape world_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p, Stream stream);
LaunchShape swept_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p, Stream stream);
LaunchShape self_collision(const KernelContext& ctx, const SelfCollisionParams& p, Stream stream);
LaunchShape gradient_sum(const KernelContext& ctx, core::Tensor world, float* sphere_cost, Stream stream);
LaunchShape pose_cost(const KernelContext& ctx, const Transform* poses, const PoseParams& p, float* cost, float* grad,
                      Stream stream);
LaunchShape limit_cost(const KernelContext& ctx, const float* q, const LimitParams& p, float* cost, float* grad_q,
                       Stream stream);
LaunchShape backward_kinematics(const KernelContext& ctx, const Transform* poses, const float* pose_grad, float* grad_q,
                                bool accumulate, Stream stream);

/// Fake quantisation of `count` FP32 bit patterns through `format` (the store path of every
/// fake-quant tensor), for checking the GPU against the format library.
void fake_quantize_bits(const uint32_t* in, uint32_t* out, size_t count, core::FpFormat format, Stream stream);

/// Checksums for the exhaustive-style check: input i (0 <= i < count) is the bit pattern
/// (i << shift) | (hash(i) & ((1 << shift) - 1)); chunk c of `chunk` inputs gets the sum over
/// its inputs of mix(i, round_trip bits). `sums` holds count / chunk words.
void fake_quantize_checksums(uint64_t count, int shift, uint64_t chunk, core::FpFormat format, uint64_t* sums,
                             Stream stream);

/// Non-zero values (sign bit ignored) among `values` values of `bytes_per_value` (4, 2, 1)
/// bytes at `data`; waits for the stream.
uint64_t count_nonzero_values(const void* data, uint64_t values, int bytes_per_value, Stream stream);

/// Storage round trip of `rows` rows through `storage` (store_row then load_row).
void storage_round_trip(const float* in, float* out, int rows, Storage storage, Stream stream);

}  // namespace vapr::planner::cuda
