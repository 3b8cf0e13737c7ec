// Workspace (workspace.h): allocation once per shape, the kernel sequence, host read-back.
#include "vapr/planner/workspace.h"

#include <fmt/format.h>

#include <cstring>

#include "vapr/planner/precision_plan.h"
#include "vapr/core/error.h"

namespace vapr::planner {

Workspace::Workspace(KernelBackend& backend, const KinematicModel& model, int max_batch, int max_horizon)
    : backend_(backend), host_model_(model), max_batch_(max_batch), max_horizon_(max_horizon) {
  const size_t items = static_cast<size_t>(max_batch) * max_horizon;
  model_ = static_cast<KinematicModel*>(backend_.allocate(sizeof(KinematicModel)));
  backend_.upload(model_, &host_model_, sizeof(KinematicModel));
  boxes_ = static_cast<Obb*>(backend_.allocate(sizeof(Obb) * kMaxObstacles));
  q_ = static_cast<float*>(backend_.allocate(items * model.dof * sizeof(float)));
  grad_q_ = static_cast<float*>(backend_.allocate(items * model.dof * sizeof(float)));
  poses_ = static_cast<Transform*>(backend_.allocate(items * (model.dof + 1) * sizeof(Transform)));
  pose_cost_ = static_cast<float*>(backend_.allocate(items * sizeof(float)));
  pose_grad_ = static_cast<float*>(backend_.allocate(items * 6 * sizeof(float)));
  limit_cost_ = static_cast<float*>(backend_.allocate(items * sizeof(float)));
  sphere_cost_ = static_cast<float*>(backend_.allocate(items * sizeof(float)));
  status_ = static_cast<uint32_t*>(backend_.allocate(sizeof(uint32_t)));
  block_amax_ = static_cast<uint32_t*>(backend_.allocate(sizeof(uint32_t) * kMaxSlices * kTensors));
  tensor_capacity_ = tensor_capacity_bytes(max_batch, max_horizon, model.spheres);
  for (void*& t : tensors_.data) t = backend_.allocate(tensor_capacity_);
}

Workspace::~Workspace() {
  for (void* t : tensors_.data) backend_.release(t);
  for (void* p : {static_cast<void*>(model_), static_cast<void*>(boxes_), static_cast<void*>(q_),
                  static_cast<void*>(grad_q_), static_cast<void*>(poses_), static_cast<void*>(pose_cost_),
                  static_cast<void*>(pose_grad_), static_cast<void*>(limit_cost_), static_cast<void*>(sphere_cost_),
                  static_cast<void*>(status_), static_cast<void*>(block_amax_)})
    backend_.release(p);
}

void Workspace::set_world(const std::vector<Obb>& boxes) {
  if (boxes.size() > static_cast<size_t>(kMaxObstacles))
    throw ConfigError(fmt::format("world has {} boxes, at most {}", boxes.size(), kMaxObstacles));
  box_count_ = static_cast<int>(boxes.size());
  if (!boxes.empty()) backend_.upload(boxes_, boxes.data(), boxes.size() * sizeof(Obb));
}

void Workspace::set_shape(int batch, int horizon, const PrecisionPlan& plan) {
  if (batch < 1 || horizon < 1 || batch > max_batch_ || horizon > max_horizon_)
    throw ConfigError(
        fmt::format("workspace shape {} x {} outside the allocated {} x {}", batch, horizon, max_batch_, max_horizon_));
  for (int t = 0; t < kTensors; ++t)
    if (plan.bytes[t] > tensor_capacity_ || plan.rows_per_batch[t] != horizon * host_model_.spheres)
      throw ConfigError("workspace: precision plan built for another shape");
  batch_ = batch;
  horizon_ = horizon;
  plan_ = plan;
}

void Workspace::upload_q(const std::vector<float>& q) {
  if (q.size() != static_cast<size_t>(batch_) * horizon_ * host_model_.dof)
    throw ConfigError(
        fmt::format("workspace: {} joint values for {} x {} x {}", q.size(), batch_, horizon_, host_model_.dof));
  backend_.upload(q_, q.data(), q.size() * sizeof(float));
}

KernelContext Workspace::context() const {
  KernelContext ctx;
  ctx.model = {model_, host_model_.dof, host_model_.spheres};
  ctx.batch = batch_;
  ctx.horizon = horizon_;
  ctx.plan = plan_;
  ctx.tensors = tensors_;
  ctx.step = step_;
  ctx.status = status_;
  ctx.block_amax = block_amax_;
  return ctx;
}

void Workspace::evaluate(const CostParams& params, bool swept) {
  const KernelContext ctx = context();
  const bool use_swept = swept && horizon_ > 1;
  backend_.forward_kinematics(ctx, q_, poses_);
  if (use_swept)
    backend_.swept_collision(ctx, world(), params.collision);
  else
    backend_.world_collision(ctx, world(), params.collision);
  backend_.self_collision(ctx, params.self);
  backend_.gradient_sum(ctx, use_swept ? core::Tensor::kClosestPtSwept : core::Tensor::kClosestPt, sphere_cost_);
  backend_.pose_cost(ctx, poses_, params.pose, pose_cost_, pose_grad_);
  backend_.limit_cost(ctx, q_, params.limits, limit_cost_, grad_q_);
  backend_.backward_kinematics(ctx, poses_, pose_grad_, grad_q_, true);
  ++step_;
}

std::vector<float> Workspace::download(const float* device_ptr, size_t count) {
  std::vector<float> out(count);
  backend_.synchronize();
  backend_.download(out.data(), device_ptr, count * sizeof(float));
  return out;
}

std::vector<uint8_t> Workspace::download_bytes(core::Tensor t) {
  std::vector<uint8_t> out(plan_.bytes[static_cast<int>(t)]);
  backend_.synchronize();
  backend_.download(out.data(), tensors_[t], out.size());
  return out;
}

std::vector<Row4> Workspace::download_rows(core::Tensor t) {
  const std::vector<uint8_t> bytes = download_bytes(t);
  const int rows = plan_.rows_per_batch[static_cast<int>(t)];
  std::vector<Row4> out(static_cast<size_t>(batch_) * rows);
  for (int b = 0; b < batch_; ++b)
    for (int r = 0; r < rows; ++r) out[static_cast<size_t>(b) * rows + r] = load_row(plan_, t, bytes.data(), b, r);
  return out;
}

std::vector<Transform> Workspace::download_poses() {
  std::vector<Transform> out(static_cast<size_t>(batch_) * horizon_ * (host_model_.dof + 1));
  backend_.synchronize();
  backend_.download(out.data(), poses_, out.size() * sizeof(Transform));
  return out;
}

uint32_t Workspace::status() {
  uint32_t s = 0;
  backend_.synchronize();
  backend_.download(&s, status_, sizeof s);
  return s;
}

}  // namespace vapr::planner
