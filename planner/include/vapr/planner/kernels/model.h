// Plain data the kernels read: the robot's kinematic tree and spheres, the world's boxes,
// and the cost parameters. Fixed-size aggregates so that one copy lives in device memory
// (or host memory for the CPU backend) and every thread reads it through a pointer.
//
// The tree keeps only actuated joints: a joint's frame is its parent joint's frame, times a
// fixed transform (the URDF origins of every fixed joint in between folded in), times the
// rotation about its axis. Spheres and the end effector hang on the nearest actuated joint
// above them (or on the base, anchor -1) with their fixed offsets folded in the same way.
#pragma once

#include <cstdint>

#include "vapr/planner/kernels/math.h"

namespace vapr::planner {

inline constexpr int kMaxDof = 8;
inline constexpr int kMaxSpheres = 64;
inline constexpr int kMaxObstacles = 64;
/// Link-pose slots FK writes per (b, h): the dof joint frames, then the end effector.
inline constexpr int kMaxPoseSlots = kMaxDof + 1;

struct KinematicModel {
  int dof = 0;
  int parent[kMaxDof] = {};                        ///< parent actuated joint, -1 for the base
  Transform fixed[kMaxDof] = {};                   ///< parent joint frame (or base) -> this joint, before rotation
  Vec3 axis[kMaxDof] = {};                         ///< unit rotation axis in the joint frame
  uint32_t descendants[kMaxDof] = {};              ///< bit k: joint k is joint j itself or below it
  float lower[kMaxDof] = {}, upper[kMaxDof] = {};  ///< position limits (rad)

  int ee_parent = -1;   ///< joint the end-effector frame hangs on
  Transform ee_offset;  ///< that joint's frame -> end effector

  int spheres = 0;
  int sphere_anchor[kMaxSpheres] = {};      ///< joint the sphere moves with, -1 for the base
  float sphere_local[kMaxSpheres][4] = {};  ///< centre in the anchor frame (m), radius (m)
  uint64_t self_pairs[kMaxSpheres] = {};    ///< bit j: pair (i, j) is checked for self-collision
  uint64_t world_spheres = 0;               ///< bit i: sphere i is checked against the world
};

/// An oriented box: world_from_box rotation and centre, half extents (m).
struct Obb {
  Transform pose;
  Vec3 half;
};

struct WorldView {
  const Obb* boxes = nullptr;  ///< host or device memory, as the backend needs
  int count = 0;
};

/// Sphere-OBB collision cost (DESIGN.md "Policies"): a sphere's penetration is
/// x = (radius + buffer) - signed_distance(centre, box) + activation; the cost is 0 for x <= 0,
/// x^2 / (2 activation) up to x = activation, then x - activation / 2 (C1), summed over boxes,
/// times weight.
struct CollisionParams {
  float buffer = 0.f;        ///< added to every radius (m); may be negative
  float activation = 0.02f;  ///< eta (m), > 0
  float weight = 1.f;
  int sweep_steps = 4;  ///< swept form: samples per segment between consecutive steps
};

/// Self-collision: pair penetration d = r_i + r_j + buffer - |c_i - c_j|, cost weight * d for
/// d > 0, summed over checked pairs.
struct SelfCollisionParams {
  float buffer = 0.f;
  float weight = 1.f;
};

/// Pose cost at the end effector: pos_weight * |p - goal|^2 + rot_weight * (3 - trace(Rg^T R)).
struct PoseParams {
  Transform goal;
  float pos_weight = 1.f;
  float rot_weight = 1.f;
  bool last_step_only = false;  ///< trajectory optimisation: only step H-1 carries the goal
};

/// Joint limits: weight * (max(0, q - (upper - margin))^2 + max(0, (lower + margin) - q)^2).
struct LimitParams {
  float margin = 0.f;
  float weight = 1.f;
};

}  // namespace vapr::planner
