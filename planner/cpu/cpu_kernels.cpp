// CPU launchers of the planner kernels (see cpu_kernels.h): plain loops over (b, h, s).
#include "vapr/planner/cpu/cpu_kernels.h"

#include <cmath>

#include "vapr/planner/kernels/collision.h"
#include "vapr/planner/kernels/costs.h"
#include "vapr/planner/kernels/kinematics.h"

namespace vapr::planner::cpu {

using core::Tensor;

namespace {

// The block pass of tensor `t` once its producer has written it (storage.h); nothing for a
// value-by-value codec.
void block_pass(const KernelContext& ctx, Tensor t) {
  for (int k = 0; k < ctx.plan.slice_count; ++k) {
    const uint64_t blocks = slice_block_count(ctx.plan, t, ctx.batch, k);
    if (blocks == 0) continue;
    const float tensor_scale = ctx.plan.codec[k][static_cast<int>(t)].tensor_scale
                                   ? core::nvfp4_tensor_scale(slice_data(ctx.plan, t, ctx.tensors[t], k),
                                                              slice_values(ctx.plan, t, ctx.batch, k))
                                   : 1.0f;
    for (uint64_t i = 0; i < blocks; ++i) block_round_trip(ctx.plan, t, ctx.tensors[t], ctx.batch, k, i, tensor_scale);
  }
}

}  // namespace

void forward_kinematics(const KernelContext& ctx, const float* q, Transform* poses) {
  const KinematicModel& m = *ctx.model.ptr;
  const int slots = m.dof + 1;
  for (int item = 0; item < ctx.items(); ++item) {
    const int b = item / ctx.horizon, h = item % ctx.horizon;
    const float* qi = q + static_cast<size_t>(item) * m.dof;
    for (int j = 0; j < m.dof; ++j)
      if (!std::isfinite(qi[j]) && ctx.status != nullptr) *ctx.status |= kStatusNonFiniteJoint;
    Transform* frames = poses + static_cast<size_t>(item) * slots;
    fk_frames(m, qi, frames);
    for (int s = 0; s < m.spheres; ++s)
      store_row(ctx.plan, Tensor::kOutSpheres, ctx.tensors[Tensor::kOutSpheres], b, h * m.spheres + s,
                fk_sphere_row(m, frames, s), ctx.step);
  }
  block_pass(ctx, Tensor::kOutSpheres);
}

void world_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) {
  const KinematicModel& m = *ctx.model.ptr;
  const int rows = ctx.horizon * m.spheres;
  for (int b = 0; b < ctx.batch; ++b)
    for (int r = 0; r < rows; ++r) {
      const Row4 sphere = load_row(ctx.plan, Tensor::kOutSpheres, ctx.tensors[Tensor::kOutSpheres], b, r);
      store_row(ctx.plan, Tensor::kClosestPt, ctx.tensors[Tensor::kClosestPt], b, r,
                world_collision_row(m, world.boxes, world.count, p, r % m.spheres, sphere), ctx.step);
    }
  block_pass(ctx, Tensor::kClosestPt);
}

void swept_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) {
  const KinematicModel& m = *ctx.model.ptr;
  const int S = m.spheres, H = ctx.horizon;
  const void* in = ctx.tensors[Tensor::kOutSpheres];
  for (int b = 0; b < ctx.batch; ++b)
    for (int h = 0; h < H; ++h)
      for (int s = 0; s < S; ++s) {
        const Row4 cur = load_row(ctx.plan, Tensor::kOutSpheres, in, b, h * S + s);
        const Row4 prev = h > 0 ? load_row(ctx.plan, Tensor::kOutSpheres, in, b, (h - 1) * S + s) : cur;
        const Row4 next = h + 1 < H ? load_row(ctx.plan, Tensor::kOutSpheres, in, b, (h + 1) * S + s) : cur;
        store_row(ctx.plan, Tensor::kClosestPtSwept, ctx.tensors[Tensor::kClosestPtSwept], b, h * S + s,
                  swept_collision_row(m, world.boxes, world.count, p, s, h, H, prev, cur, next), ctx.step);
      }
  block_pass(ctx, Tensor::kClosestPtSwept);
}

void self_collision(const KernelContext& ctx, const SelfCollisionParams& p) {
  const KinematicModel& m = *ctx.model.ptr;
  const int S = m.spheres;
  Row4 spheres[kMaxSpheres];
  for (int item = 0; item < ctx.items(); ++item) {
    const int b = item / ctx.horizon, h = item % ctx.horizon;
    for (int s = 0; s < S; ++s)
      spheres[s] = load_row(ctx.plan, Tensor::kOutSpheres, ctx.tensors[Tensor::kOutSpheres], b, h * S + s);
    for (int s = 0; s < S; ++s)
      store_row(ctx.plan, Tensor::kOutVec, ctx.tensors[Tensor::kOutVec], b, h * S + s,
                self_collision_row(m, p, spheres, s), ctx.step);
  }
  block_pass(ctx, Tensor::kOutVec);
}

void gradient_sum(const KernelContext& ctx, Tensor world, float* sphere_cost) {
  const int S = ctx.model.spheres;
  for (int item = 0; item < ctx.items(); ++item) {
    const int b = item / ctx.horizon, h = item % ctx.horizon;
    float cost = 0.f;
    for (int s = 0; s < S; ++s) {
      const int r = h * S + s;
      const Row4 w = load_row(ctx.plan, world, ctx.tensors[world], b, r);
      const Row4 v = load_row(ctx.plan, Tensor::kOutVec, ctx.tensors[Tensor::kOutVec], b, r);
      store_row(ctx.plan, Tensor::kGradOutSpheres, ctx.tensors[Tensor::kGradOutSpheres], b, r, gradient_sum_row(w, v),
                ctx.step);
      cost += w.w;
      cost += v.w;
    }
    if (sphere_cost != nullptr) sphere_cost[item] = cost;
  }
  block_pass(ctx, Tensor::kGradOutSpheres);
}

void pose_cost(const KernelContext& ctx, const Transform* poses, const PoseParams& p, float* cost, float* grad) {
  const int dof = ctx.model.dof;
  for (int item = 0; item < ctx.items(); ++item) {
    float* g = grad + static_cast<size_t>(item) * 6;
    if (p.last_step_only && item % ctx.horizon != ctx.horizon - 1) {
      for (int i = 0; i < 6; ++i) g[i] = 0.f;
      cost[item] = 0.f;
      continue;
    }
    cost[item] = planner::pose_cost(p, poses[static_cast<size_t>(item) * (dof + 1) + dof], g);
  }
}

void limit_cost(const KernelContext& ctx, const float* q, const LimitParams& p, float* cost, float* grad_q) {
  const KinematicModel& m = *ctx.model.ptr;
  for (int item = 0; item < ctx.items(); ++item) {
    float c = 0.f;
    for (int j = 0; j < m.dof; ++j) {
      const size_t i = static_cast<size_t>(item) * m.dof + j;
      c += planner::limit_cost(m, p, j, q[i], &grad_q[i]);
    }
    cost[item] = c;
  }
}

void backward_kinematics(const KernelContext& ctx, const Transform* poses, const float* pose_grad, float* grad_q,
                         bool accumulate) {
  const KinematicModel& m = *ctx.model.ptr;
  const int S = m.spheres, slots = m.dof + 1;
  float terms[kMaxSpheres][6];
  uint8_t active[kMaxSpheres];
  for (int item = 0; item < ctx.items(); ++item) {
    const int b = item / ctx.horizon, h = item % ctx.horizon;
    const Transform* frames = poses + static_cast<size_t>(item) * slots;
    for (int s = 0; s < S; ++s) {
      const Row4 g = load_row(ctx.plan, Tensor::kGradOutSpheres, ctx.tensors[Tensor::kGradOutSpheres], b, h * S + s);
      active[s] = bk_sphere_terms(m, frames, s, g, terms[s]) ? 1 : 0;
    }
    const float* pg = pose_grad != nullptr ? pose_grad + static_cast<size_t>(item) * 6 : nullptr;
    for (int j = 0; j < m.dof; ++j) {
      const float g = bk_joint_gradient(m, frames, terms, active, pg, j);
      float& out = grad_q[static_cast<size_t>(item) * m.dof + j];
      out = accumulate ? out + g : g;
    }
  }
}

}  // namespace vapr::planner::cpu
