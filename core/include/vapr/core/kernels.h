// The planner's kernels in one table: the name a launcher records in profiles and traces, and
// the CUDA function ncu reports for it. The launchers (planner/motion), the traffic model's
// tensor kernels (gpu_model) and the ncu validation all name kernels through it, so a kernel
// renamed in one place cannot silently drop out of another.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace vapr::core {

enum class Kernel : uint8_t {
  kForwardKinematics,
  kWorldCollision,
  kSweptCollision,
  kSelfCollision,
  kGradientSum,
  kBackwardKinematics,
  kPoseCost,
  kLimitCost,
  kLbfgsDirection,
  kLbfgsCandidates,
  kSmoothness,
  kCandidateReduce,
  kLineSearchSelect,
};

struct KernelNames {
  Kernel kernel;
  const char* name;           ///< in profiles, traces and reports
  const char* cuda_function;  ///< the __global__ function (planner/kernels, planner/motion/cuda)
};

inline constexpr std::array<KernelNames, 13> kKernels = {{
    {Kernel::kForwardKinematics, "forward_kinematics", "fk_kernel"},
    {Kernel::kWorldCollision, "world_collision", "world_kernel"},
    {Kernel::kSweptCollision, "swept_collision", "swept_kernel"},
    {Kernel::kSelfCollision, "self_collision", "self_kernel"},
    {Kernel::kGradientSum, "gradient_sum", "gradient_sum_kernel"},
    {Kernel::kBackwardKinematics, "backward_kinematics", "backward_kernel"},
    {Kernel::kPoseCost, "pose_cost", "pose_kernel"},
    {Kernel::kLimitCost, "limit_cost", "limit_kernel"},
    {Kernel::kLbfgsDirection, "lbfgs_direction", "direction_kernel"},
    {Kernel::kLbfgsCandidates, "lbfgs_candidates", "candidates_kernel"},
    {Kernel::kSmoothness, "smoothness", "smoothness_kernel"},
    {Kernel::kCandidateReduce, "candidate_reduce", "reduce_kernel"},
    {Kernel::kLineSearchSelect, "line_search_select", "select_kernel"},
}};

constexpr const char* kernel_name(Kernel k) { return kKernels[static_cast<size_t>(k)].name; }

/// The kernel whose CUDA function (unqualified, as ncu names it) is `function`.
constexpr std::optional<Kernel> kernel_of_cuda_function(std::string_view function) {
  for (const KernelNames& k : kKernels)
    if (function == k.cuda_function) return k.kernel;
  return std::nullopt;
}

/// The four kernels whose traffic is the tensors' (the model reports them apart).
inline constexpr std::array<Kernel, 4> kTensorKernelIds = {Kernel::kWorldCollision, Kernel::kSelfCollision,
                                                           Kernel::kForwardKinematics, Kernel::kBackwardKinematics};

// The table is in enum order, so kernel_name is an index.
static_assert([] {
  for (size_t i = 0; i < kKernels.size(); ++i)
    if (static_cast<size_t>(kKernels[i].kernel) != i) return false;
  return true;
}());

}  // namespace vapr::core
