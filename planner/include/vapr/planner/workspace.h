// Buffers for one batch shape, allocated once on a backend, and the kernel sequence of one
// cost-and-gradient evaluation over them. The optimisers (planner/motion) call evaluate() per
// iteration; tests and benchmarks use it to run the same sequence on both backends.
#pragma once

#include <vector>

#include "vapr/planner/backend.h"
#include "vapr/planner/kernels/args.h"

namespace vapr::planner {

struct CostParams {
  CollisionParams collision;
  SelfCollisionParams self;
  PoseParams pose;
  LimitParams limits;
};

class Workspace {
 public:
  Workspace(KernelBackend& backend, const KinematicModel& model, int max_batch, int max_horizon);
  ~Workspace();
  Workspace(const Workspace&) = delete;
  Workspace& operator=(const Workspace&) = delete;

  void set_world(const std::vector<Obb>& boxes);
  /// Shape and precision of the next evaluations; plan must be built for (batch, horizon).
  void set_shape(int batch, int horizon, const PrecisionPlan& plan);
  void upload_q(const std::vector<float>& q);

  /// FK, world (point form when horizon == 1 or !swept, swept otherwise), self-collision,
  /// gradient sum, pose and limit costs, backward kinematics into grad_q.
  void evaluate(const CostParams& params, bool swept);

  /// The context the kernels get (for calling them one by one).
  KernelContext context() const;
  KernelBackend& backend() { return backend_; }
  WorldView world() const { return {boxes_, box_count_}; }
  float* q() { return q_; }
  float* grad_q() { return grad_q_; }
  Transform* poses() { return poses_; }
  float* pose_cost() { return pose_cost_; }
  float* pose_grad() { return pose_grad_; }
  float* limit_cost() { return limit_cost_; }
  float* sphere_cost() { return sphere_cost_; }
  void* tensor(core::Tensor t) { return tensors_[t]; }

  /// Host copies (synchronising).
  std::vector<float> download(const float* device_ptr, size_t count);
  std::vector<Row4> download_rows(core::Tensor t);      ///< decoded to FP32, [B, H, S]
  std::vector<uint8_t> download_bytes(core::Tensor t);  ///< as stored
  std::vector<Transform> download_poses();
  uint32_t status();

  int batch() const { return batch_; }
  int horizon() const { return horizon_; }
  const PrecisionPlan& plan() const { return plan_; }
  uint32_t step() const { return step_; }

 private:
  KernelBackend& backend_;
  KinematicModel host_model_;
  int max_batch_, max_horizon_;
  int batch_ = 0, horizon_ = 1;
  PrecisionPlan plan_;
  uint32_t step_ = 0;
  KinematicModel* model_ = nullptr;
  Obb* boxes_ = nullptr;
  int box_count_ = 0;
  float* q_ = nullptr;
  float* grad_q_ = nullptr;
  Transform* poses_ = nullptr;
  float *pose_cost_ = nullptr, *pose_grad_ = nullptr, *limit_cost_ = nullptr, *sphere_cost_ = nullptr;
  uint32_t* status_ = nullptr;
  uint32_t* block_amax_ = nullptr;  ///< KernelContext::block_amax
  TensorBuffers tensors_;
  uint64_t tensor_capacity_ = 0;
};

}  // namespace vapr::planner
