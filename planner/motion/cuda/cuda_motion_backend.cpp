// The CUDA motion backend (motion_backend.h): device memory on its own stream, the cost
// kernels' CUDA launchers and the motion launchers on that stream, timed with CUDA events
// from a pool.
#include <cuda_runtime_api.h>

#include "planner/cuda/cuda_check.h"
#include "planner/cuda/cuda_kernels.h"
#include "planner/cuda/stream_memory.h"
#include "planner/motion/motion_backend.h"
#include "vapr/core/kernels.h"

namespace vapr::planner::motion {
namespace {

class EventClock final : public Clock {
 public:
  explicit EventClock(cudaStream_t stream) : stream_(stream) {}
  ~EventClock() override {
    for (cudaEvent_t e : events_) cudaEventDestroy(e);
  }
  int record() override {
    if (used_ == events_.size()) {
      cudaEvent_t e;
      VAPR_CUDA_CHECK(cudaEventCreate(&e), "cudaEventCreate");
      events_.push_back(e);
    }
    VAPR_CUDA_CHECK(cudaEventRecord(events_[used_], stream_), "cudaEventRecord");
    return static_cast<int>(used_++);
  }
  void wait() override {
    if (used_ > 0) VAPR_CUDA_CHECK(cudaEventSynchronize(events_[used_ - 1]), "cudaEventSynchronize");
  }
  double elapsed_ms(int from, int to) override {
    float ms = 0.f;
    VAPR_CUDA_CHECK(cudaEventElapsedTime(&ms, events_[from], events_[to]), "cudaEventElapsedTime");
    return ms;
  }
  void reset() override { used_ = 0; }

 private:
  cudaStream_t stream_;
  std::vector<cudaEvent_t> events_;
  size_t used_ = 0;
};

class CudaMotionBackend final : public planner::cuda::StreamMemory<MotionBackend> {
 public:
  explicit CudaMotionBackend(int device) : StreamMemory(device), clock_(stream_), profiler_(clock_) {
    cudaDeviceProp prop{};
    VAPR_CUDA_CHECK(cudaGetDeviceProperties(&prop, device), "cudaGetDeviceProperties");
    name_ = std::string("cuda:") + prop.name;
    multiprocessors_ = prop.multiProcessorCount;
  }

  std::string name() const override { return name_; }
  int multiprocessors() const override { return multiprocessors_; }

  void forward_kinematics(const KernelContext& ctx, const float* q, Transform* poses) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kForwardKinematics), KernelCall::cost(ctx));
    t.launched(planner::cuda::forward_kinematics(ctx, q, poses, stream_));
  }
  void world_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kWorldCollision), KernelCall::cost(ctx));
    t.launched(planner::cuda::world_collision(ctx, world, p, stream_));
  }
  void swept_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kSweptCollision), KernelCall::cost(ctx));
    t.launched(planner::cuda::swept_collision(ctx, world, p, stream_));
  }
  void self_collision(const KernelContext& ctx, const SelfCollisionParams& p) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kSelfCollision), KernelCall::cost(ctx));
    t.launched(planner::cuda::self_collision(ctx, p, stream_));
  }
  void gradient_sum(const KernelContext& ctx, core::Tensor world, float* sphere_cost) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kGradientSum), KernelCall::cost(ctx, world));
    t.launched(planner::cuda::gradient_sum(ctx, world, sphere_cost, stream_));
  }
  void pose_cost(const KernelContext& ctx, const Transform* poses, const PoseParams& p, float* cost,
                 float* grad) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kPoseCost), KernelCall::cost(ctx));
    t.launched(planner::cuda::pose_cost(ctx, poses, p, cost, grad, stream_));
  }
  void limit_cost(const KernelContext& ctx, const float* q, const LimitParams& p, float* cost, float* grad_q) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kLimitCost), KernelCall::cost(ctx));
    t.launched(planner::cuda::limit_cost(ctx, q, p, cost, grad_q, stream_));
  }
  void backward_kinematics(const KernelContext& ctx, const Transform* poses, const float* pose_grad, float* grad_q,
                           bool accumulate) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kBackwardKinematics),
                  KernelCall::cost(ctx, core::Tensor::kClosestPt, pose_grad != nullptr, accumulate));
    t.launched(planner::cuda::backward_kinematics(ctx, poses, pose_grad, grad_q, accumulate, stream_));
  }

  void lbfgs_direction(const LbfgsView& v, const LineSearch& ls) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kLbfgsDirection));
    t.launched(cuda::lbfgs_direction(v, ls, stream_));
  }
  void lbfgs_candidates(const LbfgsView& v, const LineSearch& ls, float* q) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kLbfgsCandidates));
    t.launched(cuda::lbfgs_candidates(v, ls, q, stream_));
  }
  void smoothness(const SmoothnessParams& sp, int candidates, const float* q, float* grad, float* cost) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kSmoothness));
    t.launched(cuda::smoothness(sp, candidates, q, grad, cost, stream_));
  }
  void candidate_reduce(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv,
                        const ReduceInputs& in) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kCandidateReduce));
    t.launched(cuda::candidate_reduce(v, ls, cv, in, stream_));
  }
  void line_search_select(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, bool first) override {
    KernelScope t(profiler_, core::kernel_name(core::Kernel::kLineSearchSelect));
    t.launched(cuda::line_search_select(v, ls, cv, first, stream_));
  }
  Profiler& profiler() override { return profiler_; }

 private:
  EventClock clock_;
  Profiler profiler_;
  std::string name_;
  int multiprocessors_ = 0;
};

}  // namespace

std::unique_ptr<MotionBackend> make_cuda_motion_backend(int device) {
  if (cuda_device_count() <= device) throw vapr::Error("no CUDA device " + std::to_string(device) + " present");
  return std::make_unique<CudaMotionBackend>(device);
}

}  // namespace vapr::planner::motion
