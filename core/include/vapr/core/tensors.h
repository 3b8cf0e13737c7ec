// The five large intermediate tensors of the planner (DESIGN.md "The five tensors").
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

namespace vapr::core {

enum class Tensor : int {
  kOutSpheres = 0,  ///< forward kinematics -> collision, self-collision; [B,H,S,4]
  kGradOutSpheres,  ///< sum of cost gradients -> backward kinematics; [B,H,S,4]
  kOutVec,          ///< self-collision cost -> gradient sum; [B,H,S,4]
  kClosestPt,       ///< sphere-OBB collision (IK) -> gradient sum; [B,S,4]
  kClosestPtSwept,  ///< swept sphere-OBB collision (TO) -> gradient sum; [B,H,S,4]
};

inline constexpr size_t kTensorCount = 5;

inline constexpr std::array<std::string_view, kTensorCount> kTensorNames = {
    "out_spheres", "grad_out_spheres", "out_vec", "closest_pt", "closest_pt_swept"};

constexpr std::string_view tensor_name(Tensor t) { return kTensorNames[static_cast<int>(t)]; }

}  // namespace vapr::core
