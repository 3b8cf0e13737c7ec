// The CPU backend: host memory and the CPU launchers.
#include "planner/backend.h"
#include "planner/cpu/cpu_kernels.h"
#include "planner/cpu/host_memory.h"

namespace vapr::planner {
namespace {

class CpuBackend final : public cpu::HostMemory<KernelBackend> {
 public:
  std::string name() const override { return "cpu"; }

  void forward_kinematics(const KernelContext& ctx, const float* q, Transform* poses) override {
    cpu::forward_kinematics(ctx, q, poses);
  }
  void world_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) override {
    cpu::world_collision(ctx, world, p);
  }
  void swept_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) override {
    cpu::swept_collision(ctx, world, p);
  }
  void self_collision(const KernelContext& ctx, const SelfCollisionParams& p) override { cpu::self_collision(ctx, p); }
  void gradient_sum(const KernelContext& ctx, core::Tensor world, float* sphere_cost) override {
    cpu::gradient_sum(ctx, world, sphere_cost);
  }
  void pose_cost(const KernelContext& ctx, const Transform* poses, const PoseParams& p, float* cost,
                 float* grad) override {
    cpu::pose_cost(ctx, poses, p, cost, grad);
  }
  void limit_cost(const KernelContext& ctx, const float* q, const LimitParams& p, float* cost, float* grad_q) override {
    cpu::limit_cost(ctx, q, p, cost, grad_q);
  }
  void backward_kinematics(const KernelContext& ctx, const Transform* poses, const float* pose_grad, float* grad_q,
                           bool accumulate) override {
    cpu::backward_kinematics(ctx, poses, pose_grad, grad_q, accumulate);
  }
};

}  // namespace

std::unique_ptr<KernelBackend> make_cpu_backend() { return std::make_unique<CpuBackend>(); }

}  // namespace vapr::planner
