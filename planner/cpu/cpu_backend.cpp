// The CPU backend: host memory and the CPU launchers.
#include <cstdlib>
#include <cstring>
#include <new>

#include "planner/backend.h"
#include "planner/cpu/cpu_kernels.h"

namespace vapr::planner {
namespace {

class CpuBackend final : public KernelBackend {
 public:
  std::string name() const override { return "cpu"; }
  bool is_device() const override { return false; }

  void* allocate(size_t bytes) override {
    void* p = std::aligned_alloc(256, (bytes + 255) / 256 * 256 + 256);
    if (p == nullptr) throw std::bad_alloc();
    std::memset(p, 0, (bytes + 255) / 256 * 256 + 256);
    return p;
  }
  void release(void* ptr) override { std::free(ptr); }
  void upload(void* dst, const void* src, size_t bytes) override { std::memcpy(dst, src, bytes); }
  void download(void* dst, const void* src, size_t bytes) override { std::memcpy(dst, src, bytes); }
  void fill_zero(void* dst, size_t bytes) override { std::memset(dst, 0, bytes); }
  void copy(void* dst, const void* src, size_t bytes) override { std::memcpy(dst, src, bytes); }
  void synchronize() override {}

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
  void limit_cost(const KernelContext& ctx, const float* q, const LimitParams& p, float* cost,
                  float* grad_q) override {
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
