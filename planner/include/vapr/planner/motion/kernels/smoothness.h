// Smoothness cost of a trajectory (__host__ __device__), for trajectory optimisation.
//
// A trajectory is H waypoints of dof joints. It starts and ends at rest: the sequence is
// padded with two copies of the first and of the last waypoint, P[0..H+3] with
// P[p] = q[clamp(p - 2, 0, H - 1)]. The cost is
//   w_vel  sum_k |D1_k|^2 + w_acc sum_k |D2_k|^2 + w_jerk sum_k |D3_k|^2
// over the forward differences of P (D1 = P[k+1] - P[k], D2 = P[k+2] - 2P[k+1] + P[k],
// D3 = P[k+3] - 3P[k+2] + 3P[k+1] - P[k]) in radians per step: velocity, acceleration and
// jerk at a unit time step. The time step is found after optimisation (trajectory.h), since
// scaling time scales the three by 1/dt, 1/dt^2, 1/dt^3. The gradient is given for interior
// waypoints only (the ends are fixed by the optimiser's mask) and added to the item gradient.
#pragma once

#include <cstddef>

#include "vapr/planner/motion/kernels/lbfgs.h"

namespace vapr::planner::motion {

struct SmoothnessParams {
  int horizon = 32;
  int dof = 7;
  float w_vel = 1.f;
  float w_acc = 1.f;
  float w_jerk = 1.f;
};

VAPR_HD VAPR_FORCEINLINE float padded_point(const float* q, int horizon, int dof, int p, int j) {
  int h = p - 2;
  h = h < 0 ? 0 : (h > horizon - 1 ? horizon - 1 : h);
  return q[static_cast<size_t>(h) * dof + j];
}

/// Difference of order r (1..3) at padded index k, joint j.
VAPR_HD VAPR_FORCEINLINE float padded_difference(const float* q, int horizon, int dof, int r, int k, int j) {
  const float p0 = padded_point(q, horizon, dof, k, j), p1 = padded_point(q, horizon, dof, k + 1, j);
  if (r == 1) return p1 - p0;
  const float p2 = padded_point(q, horizon, dof, k + 2, j);
  if (r == 2) return p2 - 2.f * p1 + p0;
  const float p3 = padded_point(q, horizon, dof, k + 3, j);
  return p3 - 3.f * p2 + 3.f * p1 - p0;
}

/// Cost of candidate trajectory `traj` (into *cost by lane 0) and its gradient added to `grad`
/// at interior waypoints.
template <class Reduce>
VAPR_HD void smoothness_body(const SmoothnessParams& sp, const float* traj, float* grad, float* cost, int lane,
                             int lanes, Reduce&& reduce) {
  const int H = sp.horizon, dof = sp.dof;
  const float w[3] = {sp.w_vel, sp.w_acc, sp.w_jerk};
  // Coefficient of P[k + t] in D_r[k].
  const float coef[3][4] = {{-1.f, 1.f, 0.f, 0.f}, {1.f, -2.f, 1.f, 0.f}, {-1.f, 3.f, -3.f, 1.f}};
  float part = 0.f;
  // Cost: D_r[k] for k = 0 .. H + 3 - r (the windows of the padded sequence).
  const int windows = H + 3;
  for (int e = lane; e < windows * dof; e += lanes) {
    const int k = e / dof, j = e % dof;
    for (int r = 1; r <= 3; ++r) {
      if (k > H + 3 - r) continue;
      const float dr = padded_difference(traj, H, dof, r, k, j);
      part += w[r - 1] * dr * dr;
    }
  }
  const float total = reduce(part, ReduceOp::kSum);
  for (int e = lane; e < H * dof; e += lanes) {
    const int h = e / dof, j = e % dof;
    if (h == 0 || h == H - 1) continue;
    const int p = h + 2;
    float gsum = 0.f;
    for (int r = 1; r <= 3; ++r)
      for (int t = 0; t <= r; ++t) {
        const int k = p - t;
        if (k < 0 || k > H + 3 - r) continue;
        gsum += 2.f * w[r - 1] * padded_difference(traj, H, dof, r, k, j) * coef[r - 1][t];
      }
    grad[e] += gsum;
  }
  if (lane == 0) *cost = total;
}

}  // namespace vapr::planner::motion
