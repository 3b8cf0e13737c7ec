// Pose, joint-limit and gradient-sum bodies, shared by both backends.
//
// Pose cost (end effector against the goal): pos_weight |p - p_g|^2 + rot_weight (3 - tr(Rg^T R)).
// Its gradient is given in the pose's own terms, as backward kinematics consumes it: d/dp (3)
// and d/dw (3) for a small world-frame rotation R -> exp([w]x) R, which with M = R Rg^T is
// rot_weight (M21 - M12, M02 - M20, M10 - M01).
// Gradient sum: grad_out_spheres = world-collision row + self-collision row (xyz; w = 0), and
// the sphere cost of the item is the sum of both rows' w over spheres, in index order.
#pragma once

#include "vapr/planner/kernels/model.h"
#include "vapr/planner/kernels/storage.h"

namespace vapr::planner {

/// Cost at end-effector pose `ee`; grad gets 6 floats (position, rotation).
VAPR_HD inline float pose_cost(const PoseParams& p, const Transform& ee, float* grad) {
  const Vec3 e = translation(ee) - translation(p.goal);
  float trace = 0.f;
  float mm[9];
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      mm[3 * i + k] =
          ee.r[3 * i] * p.goal.r[3 * k] + ee.r[3 * i + 1] * p.goal.r[3 * k + 1] + ee.r[3 * i + 2] * p.goal.r[3 * k + 2];
  trace = mm[0] + mm[4] + mm[8];
  grad[0] = 2.f * p.pos_weight * e.x;
  grad[1] = 2.f * p.pos_weight * e.y;
  grad[2] = 2.f * p.pos_weight * e.z;
  grad[3] = p.rot_weight * (mm[7] - mm[5]);
  grad[4] = p.rot_weight * (mm[2] - mm[6]);
  grad[5] = p.rot_weight * (mm[3] - mm[1]);
  return p.pos_weight * dot(e, e) + p.rot_weight * (3.f - trace);
}

/// Limit cost of joint j at angle q; writes d cost / d q.
VAPR_HD VAPR_FORCEINLINE float limit_cost(const KinematicModel& m, const LimitParams& p, int j, float q, float* grad) {
  const float hi = q - (m.upper[j] - p.margin);
  const float lo = (m.lower[j] + p.margin) - q;
  float cost = 0.f, g = 0.f;
  if (hi > 0.f) {
    cost += hi * hi;
    g += 2.f * hi;
  }
  if (lo > 0.f) {
    cost += lo * lo;
    g -= 2.f * lo;
  }
  *grad = p.weight * g;
  return p.weight * cost;
}

VAPR_HD VAPR_FORCEINLINE Row4 gradient_sum_row(Row4 world, Row4 self) {
  return {world.x + self.x, world.y + self.y, world.z + self.z, 0.f};
}

}  // namespace vapr::planner
