// Collision bodies: sphere-OBB world cost (point form for IK, swept form for trajectory
// optimisation) and sphere-sphere self-collision, each producing one row per sphere:
// xyz = gradient of the cost with respect to the sphere centre, w = the cost it owns.
//
// Swept form (TO): a trajectory's world cost is the point cost summed over K samples per
// segment, p(t) = c_h + t (c_{h+1} - c_h), t = k/K, k = 0..K-1, plus the last step's point.
// Step h owns its segment's samples; its gradient gathers (1 - t) of its own segment's sample
// gradients and t of the previous segment's, so the per-step rows sum to the exact gradient.
// Self-collision: each sphere's row holds the gradient of all its checked pairs and half their
// cost, so the rows sum to the total.
#pragma once

#include "vapr/planner/kernels/model.h"
#include "vapr/planner/kernels/storage.h"

namespace vapr::planner {

struct BoxDistance {
  float distance = 0.f;  ///< signed: positive outside, negative inside (m)
  Vec3 gradient;         ///< d distance / d point (unit length)
};

/// Signed distance from a point to an oriented box and its gradient.
VAPR_HD inline BoxDistance box_signed_distance(const Obb& box, Vec3 p) {
  const Vec3 l = rotate_inverse(box.pose, p - translation(box.pose));
  const float lv[3] = {l.x, l.y, l.z};
  const float hv[3] = {box.half.x, box.half.y, box.half.z};
  float q[3], o[3];
  float outside2 = 0.f;
  for (int i = 0; i < 3; ++i) {
    q[i] = fabsf(lv[i]) - hv[i];
    o[i] = q[i] > 0.f ? q[i] : 0.f;
    outside2 += o[i] * o[i];
  }
  float n[3] = {0.f, 0.f, 0.f};
  BoxDistance out;
  if (outside2 > 0.f) {
    const float d = sqrtf(outside2);
    for (int i = 0; i < 3; ++i) n[i] = copysignf(o[i] / d, lv[i]);
    out.distance = d;
  } else {
    int k = 0;
    if (q[1] > q[k]) k = 1;
    if (q[2] > q[k]) k = 2;
    n[k] = copysignf(1.f, lv[k]);
    out.distance = q[k];
  }
  out.gradient = rotate(box.pose, Vec3{n[0], n[1], n[2]});
  return out;
}

/// The C1 activation of CollisionParams; writes d cost / d x.
VAPR_HD VAPR_FORCEINLINE float activation_cost(float x, float eta, float* slope) {
  if (x <= 0.f) {
    *slope = 0.f;
    return 0.f;
  }
  if (x < eta) {
    *slope = x / eta;
    return 0.5f * x * x / eta;
  }
  *slope = 1.f;
  return x - 0.5f * eta;
}

/// World cost of one sphere at `c` (radius r) and its gradient (already weighted).
VAPR_HD inline float sphere_world_cost(const Obb* boxes, int count, const CollisionParams& p, Vec3 c, float r,
                                       Vec3* grad) {
  float cost = 0.f;
  Vec3 g;
  for (int i = 0; i < count; ++i) {
    const BoxDistance d = box_signed_distance(boxes[i], c);
    float slope;
    cost += activation_cost(r + p.buffer - d.distance + p.activation, p.activation, &slope);
    if (slope != 0.f) g = g - slope * d.gradient;
  }
  *grad = p.weight * g;
  return p.weight * cost;
}

/// closest_pt row of sphere s at one step (IK): gradient and cost; zero for spheres left out of
/// world collision (the fixed base).
VAPR_HD inline Row4 world_collision_row(const KinematicModel& m, const Obb* boxes, int count, const CollisionParams& p,
                                        int s, Row4 sphere) {
  if (!((m.world_spheres >> s) & 1u)) return {};
  Vec3 g;
  const float cost = sphere_world_cost(boxes, count, p, {sphere.x, sphere.y, sphere.z}, sphere.w, &g);
  return {g.x, g.y, g.z, cost};
}

/// closest_pt_swept row of sphere s at step h of `horizon`: prev/next are the sphere at h-1 and
/// h+1 (ignored at the ends).
VAPR_HD inline Row4 swept_collision_row(const KinematicModel& m, const Obb* boxes, int count, const CollisionParams& p,
                                        int s, int h, int horizon, Row4 prev, Row4 cur, Row4 next) {
  if (!((m.world_spheres >> s) & 1u)) return {};
  const Vec3 c{cur.x, cur.y, cur.z};
  const int k_steps = p.sweep_steps > 0 ? p.sweep_steps : 1;
  const float inv_k = 1.f / static_cast<float>(k_steps);
  float cost = 0.f;
  Vec3 grad, g;
  if (h + 1 < horizon) {
    const Vec3 d = Vec3{next.x, next.y, next.z} - c;
    for (int k = 0; k < k_steps; ++k) {
      const float t = static_cast<float>(k) * inv_k;
      cost += sphere_world_cost(boxes, count, p, c + t * d, cur.w, &g);
      grad = grad + (1.f - t) * g;
    }
  } else {
    cost += sphere_world_cost(boxes, count, p, c, cur.w, &g);
    grad = grad + g;
  }
  if (h > 0) {
    const Vec3 a{prev.x, prev.y, prev.z};
    const Vec3 d = c - a;
    for (int k = 1; k < k_steps; ++k) {
      const float t = static_cast<float>(k) * inv_k;
      sphere_world_cost(boxes, count, p, a + t * d, prev.w, &g);
      grad = grad + t * g;
    }
  }
  return {grad.x, grad.y, grad.z, cost};
}

namespace detail {
VAPR_HD VAPR_FORCEINLINE int lowest_bit(uint64_t x) {
#if defined(__CUDA_ARCH__)
  return __ffsll(static_cast<long long>(x)) - 1;
#else
  return __builtin_ctzll(x);
#endif
}
}  // namespace detail

/// out_vec row of sphere i, from all spheres of the same (b, h) item.
VAPR_HD inline Row4 self_collision_row(const KinematicModel& m, const SelfCollisionParams& p, const Row4* spheres,
                                       int i) {
  const Row4 si = spheres[i];
  const Vec3 ci{si.x, si.y, si.z};
  Vec3 grad;
  float cost = 0.f;
  for (uint64_t mask = m.self_pairs[i]; mask != 0; mask &= mask - 1) {
    const Row4 sj = spheres[detail::lowest_bit(mask)];
    const Vec3 diff = ci - Vec3{sj.x, sj.y, sj.z};
    const float dist = norm(diff);
    const float pen = si.w + sj.w + p.buffer - dist;
    if (pen <= 0.f || dist <= 0.f) continue;
    cost += 0.5f * p.weight * pen;
    grad = grad - (p.weight / dist) * diff;
  }
  return {grad.x, grad.y, grad.z, cost};
}

}  // namespace vapr::planner
