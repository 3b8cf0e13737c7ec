// Forward and backward kinematics bodies (one (b, h) item at a time), shared by both backends.
//
// Forward: joint angles -> the dof joint frames and the end-effector pose (FP32, "link poses")
// and one out_spheres row per sphere. Backward: the gradient of the cost with respect to sphere
// centres (grad_out_spheres) and the end-effector pose -> joint gradients, via
//   dC/dq_j = a_j . ( sum_s p_s x g_s  -  o_j x sum_s g_s )  +  g_p . (a_j x (p_ee - o_j)) + g_w . a_j
// over the spheres below joint j (world axis a_j, origin o_j). Sphere centres are recomputed
// from the FP32 link poses, so the gradient does not depend on out_spheres' storage format.
// All-zero sphere gradients (most of them) are skipped.
#pragma once

#include "vapr/planner/kernels/model.h"
#include "vapr/planner/kernels/storage.h"

namespace vapr::planner {

/// poses[0..dof-1]: joint frames; poses[dof]: end effector. q holds dof angles.
VAPR_HD inline void fk_frames(const KinematicModel& m, const float* q, Transform* poses) {
  for (int j = 0; j < m.dof; ++j) {
    const Transform before = m.parent[j] < 0 ? m.fixed[j] : compose(poses[m.parent[j]], m.fixed[j]);
    poses[j] = compose(before, axis_rotation(m.axis[j], q[j]));
  }
  poses[m.dof] = m.ee_parent < 0 ? m.ee_offset : compose(poses[m.ee_parent], m.ee_offset);
}

/// World centre of sphere s from the joint frames.
VAPR_HD VAPR_FORCEINLINE Vec3 sphere_centre(const KinematicModel& m, const Transform* poses, int s) {
  const Vec3 c{m.sphere_local[s][0], m.sphere_local[s][1], m.sphere_local[s][2]};
  const int a = m.sphere_anchor[s];
  return a < 0 ? c : apply(poses[a], c);
}

/// The out_spheres row of sphere s: world centre and radius.
VAPR_HD VAPR_FORCEINLINE Row4 fk_sphere_row(const KinematicModel& m, const Transform* poses, int s) {
  const Vec3 p = sphere_centre(m, poses, s);
  return {p.x, p.y, p.z, m.sphere_local[s][3]};
}

/// Backward terms of one sphere: force g and moment p x g (6 floats). Returns false, writing
/// nothing, when the gradient is all zero or the sphere hangs on the base (no joint moves it).
VAPR_HD inline bool bk_sphere_terms(const KinematicModel& m, const Transform* poses, int s, Row4 g, float* terms) {
  if ((g.x == 0.f && g.y == 0.f && g.z == 0.f) || m.sphere_anchor[s] < 0) return false;
  const Vec3 p = sphere_centre(m, poses, s);
  const Vec3 f{g.x, g.y, g.z};
  const Vec3 mo = cross(p, f);
  terms[0] = f.x;
  terms[1] = f.y;
  terms[2] = f.z;
  terms[3] = mo.x;
  terms[4] = mo.y;
  terms[5] = mo.z;
  return true;
}

/// dC/dq_j from the sphere terms of one item (active[s] marks spheres with terms) and the
/// end-effector pose gradient (position 3, rotation 3; nullptr for none). Spheres are summed in
/// index order so both backends add in the same order.
VAPR_HD inline float bk_joint_gradient(const KinematicModel& m, const Transform* poses, const float (*terms)[6],
                                       const uint8_t* active, const float* pose_grad, int j) {
  Vec3 force, moment;
  const uint32_t below = m.descendants[j];
  for (int s = 0; s < m.spheres; ++s) {
    if (!active[s] || !((below >> m.sphere_anchor[s]) & 1u)) continue;
    force = force + Vec3{terms[s][0], terms[s][1], terms[s][2]};
    moment = moment + Vec3{terms[s][3], terms[s][4], terms[s][5]};
  }
  const Vec3 a = rotate(poses[j], m.axis[j]);
  const Vec3 o = translation(poses[j]);
  float grad = dot(a, moment - cross(o, force));
  if (pose_grad != nullptr && m.ee_parent >= 0 && ((below >> m.ee_parent) & 1u)) {
    const Vec3 gp{pose_grad[0], pose_grad[1], pose_grad[2]};
    const Vec3 gw{pose_grad[3], pose_grad[4], pose_grad[5]};
    grad += dot(gp, cross(a, translation(poses[m.dof]) - o)) + dot(gw, a);
  }
  return grad;
}

}  // namespace vapr::planner
