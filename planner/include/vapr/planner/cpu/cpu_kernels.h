// CPU launchers: each runs one kernel body over the batch in the same decomposition and the
// same summation order as the CUDA launcher, on host memory. Used by the CPU backend.
#pragma once

#include "vapr/planner/kernels/args.h"

namespace vapr::planner::cpu {

void forward_kinematics(const KernelContext& ctx, const float* q, Transform* poses);
void world_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p);
void swept_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p);
void self_collision(const KernelContext& ctx, const SelfCollisionParams& p);
void gradient_sum(const KernelContext& ctx, core::Tensor world, float* sphere_cost);
void pose_cost(const KernelContext& ctx, const Transform* poses, const PoseParams& p, float* cost, float* grad);
void limit_cost(const KernelContext& ctx, const float* q, const LimitParams& p, float* cost, float* grad_q);
void backward_kinematics(const KernelContext& ctx, const Transform* poses, const float* pose_grad, float* grad_q,
                         bool accumulate);

}  // namespace vapr::planner::cpu
