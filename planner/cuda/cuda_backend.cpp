// The CUDA backend: device memory on one stream and the CUDA launchers.
#include <cuda_runtime_api.h>

#include "planner/backend.h"
#include "planner/cuda/cuda_check.h"
#include "planner/cuda/cuda_kernels.h"
#include "planner/cuda/stream_memory.h"

namespace vapr::planner {
namespace {

class CudaBackend final : public cuda::StreamMemory<KernelBackend> {
 public:
  explicit CudaBackend(int device) : StreamMemory(device), device_(device) {
    cudaDeviceProp prop{};
    VAPR_CUDA_CHECK(cudaGetDeviceProperties(&prop, device), "cudaGetDeviceProperties");
    name_ = std::string("cuda:") + prop.name;
  }

  std::string name() const override { return name_; }

  void forward_kinematics(const KernelContext& ctx, const float* q, Transform* poses) override {
    cuda::forward_kinematics(ctx, q, poses, stream_);
  }
  void world_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) override {
    cuda::world_collision(ctx, world, p, stream_);
  }
  void swept_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) override {
    cuda::swept_collision(ctx, world, p, stream_);
  }
  void self_collision(const KernelContext& ctx, const SelfCollisionParams& p) override {
    cuda::self_collision(ctx, p, stream_);
  }
  void gradient_sum(const KernelContext& ctx, core::Tensor world, float* sphere_cost) override {
    cuda::gradient_sum(ctx, world, sphere_cost, stream_);
  }
  void pose_cost(const KernelContext& ctx, const Transform* poses, const PoseParams& p, float* cost,
                 float* grad) override {
    cuda::pose_cost(ctx, poses, p, cost, grad, stream_);
  }
  void limit_cost(const KernelContext& ctx, const float* q, const LimitParams& p, float* cost, float* grad_q) override {
    cuda::limit_cost(ctx, q, p, cost, grad_q, stream_);
  }
  void backward_kinematics(const KernelContext& ctx, const Transform* poses, const float* pose_grad, float* grad_q,
                           bool accumulate) override {
    cuda::backward_kinematics(ctx, poses, pose_grad, grad_q, accumulate, stream_);
  }

  cudaStream_t stream() const { return stream_; }

 private:
  int device_;
  std::string name_;
};

}  // namespace

int cuda_device_count() {
  int count = 0;
  if (cudaGetDeviceCount(&count) != cudaSuccess) {
    cudaGetLastError();  // clear the sticky "no device" error
    return 0;
  }
  return count;
}

std::unique_ptr<KernelBackend> make_cuda_backend(int device) {
  if (cuda_device_count() <= device) throw vapr::Error("no CUDA device " + std::to_string(device) + " present");
  return std::make_unique<CudaBackend>(device);
}

}  // namespace vapr::planner
