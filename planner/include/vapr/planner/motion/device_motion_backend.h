// The one motion backend (motion_backend.h), written once over the device it runs on: the
// eight cost kernels of vapr/planner/backend.h and the five motion kernels, each timed by the
// profiler under its core::Kernel name and launched through the device's launcher.
//
// A Device supplies
//   template <class Base> using Memory   the memory half, deriving from Base
//                                        (vapr/planner/cpu/host_memory.h, vapr/planner/cuda/stream_memory.h);
//   using Clock                          the profiler's markers, made from that memory;
//   static LaunchShape launch(Memory&, launcher, args...)
//                                        runs one launcher (CUDA: on the memory's stream);
//   one constexpr launcher per kernel, named as the backend's methods are.
// The CPU device is planner/motion/cpu/cpu_motion_backend.cpp, the CUDA device
// planner/motion/cuda/cuda_motion_backend.cpp; nothing else forwards kernels.
#pragma once

#include <string>
#include <utility>

#include "vapr/planner/motion/motion_backend.h"
#include "vapr/core/kernels.h"

namespace vapr::planner::motion {

template <class Device>
class DeviceMotionBackend final : public Device::template Memory<MotionBackend> {
  using Memory = typename Device::template Memory<MotionBackend>;
  using K = core::Kernel;

 public:
  /// `name` as name() reports it ("cpu", "cuda:<GPU>"); `multiprocessors` 0 on the CPU; the
  /// rest go to the memory half (the CUDA device number).
  template <class... MemoryArgs>
  DeviceMotionBackend(std::string name, int multiprocessors, MemoryArgs&&... memory_args)
      : Memory(std::forward<MemoryArgs>(memory_args)...),
        clock_(static_cast<Memory&>(*this)),
        profiler_(clock_),
        name_(std::move(name)),
        multiprocessors_(multiprocessors) {}

  std::string name() const override { return name_; }
  int multiprocessors() const override { return multiprocessors_; }
  Profiler& profiler() override { return profiler_; }

  void forward_kinematics(const KernelContext& ctx, const float* q, Transform* poses) override {
    run(K::kForwardKinematics, KernelCall::cost(ctx), Device::forward_kinematics, ctx, q, poses);
  }
  void world_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) override {
    run(K::kWorldCollision, KernelCall::cost(ctx), Device::world_collision, ctx, world, p);
  }
  void swept_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) override {
    run(K::kSweptCollision, KernelCall::cost(ctx), Device::swept_collision, ctx, world, p);
  }
  void self_collision(const KernelContext& ctx, const SelfCollisionParams& p) override {
    run(K::kSelfCollision, KernelCall::cost(ctx), Device::self_collision, ctx, p);
  }
  void gradient_sum(const KernelContext& ctx, core::Tensor world, float* sphere_cost) override {
    run(K::kGradientSum, KernelCall::cost(ctx, world), Device::gradient_sum, ctx, world, sphere_cost);
  }
  void pose_cost(const KernelContext& ctx, const Transform* poses, const PoseParams& p, float* cost,
                 float* grad) override {
    run(K::kPoseCost, KernelCall::cost(ctx), Device::pose_cost, ctx, poses, p, cost, grad);
  }
  void limit_cost(const KernelContext& ctx, const float* q, const LimitParams& p, float* cost, float* grad_q) override {
    run(K::kLimitCost, KernelCall::cost(ctx), Device::limit_cost, ctx, q, p, cost, grad_q);
  }
  void backward_kinematics(const KernelContext& ctx, const Transform* poses, const float* pose_grad, float* grad_q,
                           bool accumulate) override {
    run(K::kBackwardKinematics, KernelCall::cost(ctx, core::Tensor::kClosestPt, pose_grad != nullptr, accumulate),
        Device::backward_kinematics, ctx, poses, pose_grad, grad_q, accumulate);
  }

  void lbfgs_direction(const LbfgsView& v, const LineSearch& ls) override {
    run(K::kLbfgsDirection, {}, Device::lbfgs_direction, v, ls);
  }
  void lbfgs_candidates(const LbfgsView& v, const LineSearch& ls, float* q) override {
    run(K::kLbfgsCandidates, {}, Device::lbfgs_candidates, v, ls, q);
  }
  void smoothness(const SmoothnessParams& sp, int candidates, const float* q, float* grad, float* cost) override {
    run(K::kSmoothness, {}, Device::smoothness, sp, candidates, q, grad, cost);
  }
  void candidate_reduce(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv,
                        const ReduceInputs& in) override {
    run(K::kCandidateReduce, {}, Device::candidate_reduce, v, ls, cv, in);
  }
  void line_search_select(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, bool first) override {
    run(K::kLineSearchSelect, {}, Device::line_search_select, v, ls, cv, first);
  }

 private:
  /// One timed call: the scope's markers bracket the launch, which reports its shape.
  template <class Launcher, class... Args>
  void run(K kernel, const KernelCall& call, Launcher launcher, const Args&... args) {
    KernelScope scope(profiler_, kernel, call);
    scope.launched(Device::launch(static_cast<Memory&>(*this), launcher, args...));
  }

  typename Device::Clock clock_;
  Profiler profiler_;
  std::string name_;
  int multiprocessors_;
};

}  // namespace vapr::planner::motion
