// What every kernel launch shares: the robot, the batch shape, the precision plan, the five
// tensor buffers and the invocation counter. Pointers are to host memory for the CPU backend
// and to device memory for the CUDA backend; nothing here owns memory.
#pragma once

#include <cstdint>

#include "vapr/planner/kernels/model.h"
#include "vapr/planner/kernels/storage.h"

namespace vapr::planner {

/// A status word kernels raise (bitwise or) when their input is unusable; 0 is success.
enum KernelStatus : uint32_t {
  kStatusOk = 0,
  kStatusNonFiniteJoint = 1u << 0,  ///< forward kinematics saw a NaN or Inf joint angle
};

struct ModelRef {
  const KinematicModel* ptr = nullptr;  ///< in the backend's memory
  int dof = 0;                          ///< copies of ptr->dof and ptr->spheres for launch shapes
  int spheres = 0;
};

/// The 1-D launch shape a CUDA launcher used (0 where nothing was launched, and on the CPU),
/// returned so that trace capture can record it.
struct LaunchShape {
  unsigned grid = 0;
  unsigned block = 0;
};

struct TensorBuffers {
  void* data[kTensors] = {};
  VAPR_HD void* operator[](core::Tensor t) const { return data[static_cast<int>(t)]; }
};

struct KernelContext {
  ModelRef model;
  int batch = 0;    ///< B: seeds x line-search points
  int horizon = 1;  ///< H: 1 for IK, trajectory steps for TO
  PrecisionPlan plan;
  TensorBuffers tensors;
  uint32_t step = 0;           ///< invocation counter (stochastic rounding stream)
  uint32_t* status = nullptr;  ///< optional KernelStatus word in the backend's memory
  /// kMaxSlices x kTensors words of the backend's memory: the CUDA block pass's NVFP4 amax
  uint32_t* block_amax = nullptr;

  VAPR_HD int items() const { return batch * horizon; }
};

}  // namespace vapr::planner
