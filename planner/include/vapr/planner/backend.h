// The kernel API the optimisers call: one interface, implemented once for the CPU (tests, CI,
// small runs) and the GPU by planner/motion's backend (vapr/planner/motion/device_motion_backend.h), each
// device running the same __host__ __device__ bodies.
//
// Buffers are allocated once through the backend and reused; every call is asynchronous on
// the backend's stream (the CPU backend runs it at once) and synchronize() waits for all.
// Kernel order for one cost-and-gradient evaluation:
//   forward_kinematics -> world_collision (IK) | swept_collision (TO) -> self_collision
//   -> gradient_sum -> pose_cost, limit_cost -> backward_kinematics (accumulating into grad_q).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "vapr/planner/kernels/args.h"

namespace vapr::planner {

class KernelBackend {
 public:
  virtual ~KernelBackend() = default;
  virtual std::string name() const = 0;
  virtual bool is_device() const = 0;
  /// SMs the process may use (under CUDA MPS, the slice's); 0 for the CPU.
  virtual int multiprocessors() const { return 0; }
  /// Makes the backend's device the calling thread's current one (CUDA: cudaSetDevice). The CUDA
  /// runtime keeps the current device per thread and a launch on another device's stream fails,
  /// so a thread other than the one that made the backend calls this before using it.
  virtual void bind_thread() {}

  virtual void* allocate(size_t bytes) = 0;  ///< zero-filled
  virtual void release(void* ptr) = 0;
  virtual void upload(void* dst, const void* src, size_t bytes) = 0;
  virtual void download(void* dst, const void* src, size_t bytes) = 0;
  virtual void fill_zero(void* dst, size_t bytes) = 0;
  /// Copy within the backend's memory (device to device), asynchronous.
  virtual void copy(void* dst, const void* src, size_t bytes) = 0;
  virtual void synchronize() = 0;
  /// Values among `values` stored values of `bytes_per_value` (4, 2 or 1) bytes at `data` that
  /// are not zero (+0 or -0, the sign bit being each value's top bit); synchronising. Trace
  /// capture uses it for the tensors' fraction of non-zero entries.
  virtual uint64_t count_nonzero(const void* data, uint64_t values, int bytes_per_value) = 0;
  /// out[i] = FP32 bits of the fake-quant store of FP32 bits in[i] through `format` (what a
  /// fake-quant tensor holds), for `count` values in the backend's memory; synchronising.
  /// The tensor dumps that are replayed through the RTL (traces/README.md) come from here.
  virtual void fake_quantize(const uint32_t* in, uint32_t* out, size_t count, const core::FpFormat& format) = 0;

  /// q [B,H,dof] -> poses [B,H,dof+1] and out_spheres.
  virtual void forward_kinematics(const KernelContext& ctx, const float* q, Transform* poses) = 0;
  /// out_spheres -> closest_pt (point form, every step).
  virtual void world_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) = 0;
  /// out_spheres -> closest_pt_swept.
  virtual void swept_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) = 0;
  /// out_spheres -> out_vec.
  virtual void self_collision(const KernelContext& ctx, const SelfCollisionParams& p) = 0;
  /// world (kClosestPt or kClosestPtSwept) + out_vec -> grad_out_spheres; sphere_cost [B,H].
  virtual void gradient_sum(const KernelContext& ctx, core::Tensor world, float* sphere_cost) = 0;
  /// poses -> cost [B,H], grad [B,H,6] (zero where the step carries no goal).
  virtual void pose_cost(const KernelContext& ctx, const Transform* poses, const PoseParams& p, float* cost,
                         float* grad) = 0;
  /// q -> cost [B,H], grad_q [B,H,dof] (written, not accumulated).
  virtual void limit_cost(const KernelContext& ctx, const float* q, const LimitParams& p, float* cost,
                          float* grad_q) = 0;
  /// grad_out_spheres (+ pose_grad [B,H,6] or nullptr) -> grad_q [B,H,dof], added when accumulate.
  virtual void backward_kinematics(const KernelContext& ctx, const Transform* poses, const float* pose_grad,
                                   float* grad_q, bool accumulate) = 0;
};

/// Number of usable CUDA devices; 0 when built without CUDA or when none is present.
int cuda_device_count();

}  // namespace vapr::planner
