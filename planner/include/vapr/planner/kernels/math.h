// Small fixed-size vector and rigid-transform arithmetic shared by host and device kernels.
//
// The planner's kernels are written once as __host__ __device__ code (STYLE.md 2), so they
// cannot use Eigen or CUDA's float3 helpers. These types are plain aggregates of float in
// SI units (metres, radians); a Transform maps child-frame points into the parent frame.
#pragma once

#include <cmath>

#include "vapr/core/host_device.h"

namespace vapr::planner {

struct Vec3 {
  float x = 0.f, y = 0.f, z = 0.f;
};

VAPR_HD VAPR_FORCEINLINE Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
VAPR_HD VAPR_FORCEINLINE Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
VAPR_HD VAPR_FORCEINLINE Vec3 operator*(float s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
VAPR_HD VAPR_FORCEINLINE float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
VAPR_HD VAPR_FORCEINLINE Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
VAPR_HD VAPR_FORCEINLINE float norm(Vec3 a) { return sqrtf(dot(a, a)); }

/// Rotation r (row-major 3x3) and translation t: p_parent = r * p_child + t.
struct Transform {
  float r[9] = {1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f};
  float t[3] = {0.f, 0.f, 0.f};
};

/// Column `c` of the rotation: the child frame's axis c in parent coordinates.
VAPR_HD VAPR_FORCEINLINE Vec3 column(const Transform& a, int c) { return {a.r[c], a.r[3 + c], a.r[6 + c]}; }
VAPR_HD VAPR_FORCEINLINE Vec3 translation(const Transform& a) { return {a.t[0], a.t[1], a.t[2]}; }

VAPR_HD VAPR_FORCEINLINE Vec3 rotate(const Transform& a, Vec3 v) {
  return {a.r[0] * v.x + a.r[1] * v.y + a.r[2] * v.z, a.r[3] * v.x + a.r[4] * v.y + a.r[5] * v.z,
          a.r[6] * v.x + a.r[7] * v.y + a.r[8] * v.z};
}
/// r^T v: a parent-frame vector in child coordinates.
VAPR_HD VAPR_FORCEINLINE Vec3 rotate_inverse(const Transform& a, Vec3 v) {
  return {a.r[0] * v.x + a.r[3] * v.y + a.r[6] * v.z, a.r[1] * v.x + a.r[4] * v.y + a.r[7] * v.z,
          a.r[2] * v.x + a.r[5] * v.y + a.r[8] * v.z};
}
VAPR_HD VAPR_FORCEINLINE Vec3 apply(const Transform& a, Vec3 p) { return rotate(a, p) + translation(a); }

/// a * b (apply b first).
VAPR_HD inline Transform compose(const Transform& a, const Transform& b) {
  Transform out;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      out.r[3 * i + j] = a.r[3 * i] * b.r[j] + a.r[3 * i + 1] * b.r[3 + j] + a.r[3 * i + 2] * b.r[6 + j];
    out.t[i] = a.r[3 * i] * b.t[0] + a.r[3 * i + 1] * b.t[1] + a.r[3 * i + 2] * b.t[2] + a.t[i];
  }
  return out;
}

/// Rotation by `angle` about the unit `axis` (Rodrigues), no translation.
VAPR_HD inline Transform axis_rotation(Vec3 axis, float angle) {
  float s, c;
#if defined(__CUDA_ARCH__)
  sincosf(angle, &s, &c);
#else
  s = std::sin(angle);
  c = std::cos(angle);
#endif
  const float v = 1.f - c;
  Transform out;
  out.r[0] = c + axis.x * axis.x * v;
  out.r[1] = axis.x * axis.y * v - axis.z * s;
  out.r[2] = axis.x * axis.z * v + axis.y * s;
  out.r[3] = axis.y * axis.x * v + axis.z * s;
  out.r[4] = c + axis.y * axis.y * v;
  out.r[5] = axis.y * axis.z * v - axis.x * s;
  out.r[6] = axis.z * axis.x * v - axis.y * s;
  out.r[7] = axis.z * axis.y * v + axis.x * s;
  out.r[8] = c + axis.z * axis.z * v;
  return out;
}

}  // namespace vapr::planner
