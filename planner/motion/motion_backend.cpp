// Profiler and the CPU motion backend (motion_backend.h): part 1's CPU launchers and the CPU
// motion launchers on host memory, timed with steady_clock.
#include "planner/motion/motion_backend.h"

#include <chrono>

#include "planner/cpu/cpu_kernels.h"
#include "planner/cpu/host_memory.h"
#include "vapr/core/error.h"

namespace vapr::planner::motion {

void Profiler::begin_phase(const std::string& name) {
  if (phase_begin_ >= 0) end_phase();
  phase_ = name;
  phase_begin_ = clock_.record();
}

void Profiler::end_phase() {
  if (phase_begin_ < 0) return;
  pending_.push_back({phase_, "", phase_begin_, clock_.record()});
  phase_begin_ = -1;
  phase_ = "other";
}

int Profiler::kernel_begin() { return kernel_timing_ ? clock_.record() : -1; }

void Profiler::kernel_end(const char* kernel, int begin_marker) {
  if (begin_marker < 0) {
    ++totals_[phase_].kernels[kernel].calls;
    return;
  }
  pending_.push_back({phase_, kernel, begin_marker, clock_.record()});
}

Profile Profiler::take() {
  if (phase_begin_ >= 0) end_phase();
  clock_.wait();
  for (const Pending& p : pending_) {
    const double ms = clock_.elapsed_ms(p.from, p.to);
    PhaseStat& ph = totals_[p.phase];
    if (p.kernel.empty()) {
      ++ph.count;
      ph.ms += ms;
    } else {
      KernelStat& k = ph.kernels[p.kernel];
      ++k.calls;
      k.ms += ms;
    }
  }
  pending_.clear();
  clock_.reset();
  Profile out;
  out.swap(totals_);
  return out;
}

namespace {

class SteadyClock final : public Clock {
 public:
  int record() override {
    marks_.push_back(std::chrono::steady_clock::now());
    return static_cast<int>(marks_.size()) - 1;
  }
  void wait() override {}
  double elapsed_ms(int from, int to) override {
    return std::chrono::duration<double, std::milli>(marks_[to] - marks_[from]).count();
  }
  void reset() override { marks_.clear(); }

 private:
  std::vector<std::chrono::steady_clock::time_point> marks_;
};

class CpuMotionBackend final : public planner::cpu::HostMemory<MotionBackend> {
 public:
  CpuMotionBackend() : profiler_(clock_) {}
  std::string name() const override { return "cpu"; }

  void forward_kinematics(const KernelContext& ctx, const float* q, Transform* poses) override {
    KernelScope t(profiler_, "forward_kinematics");
    planner::cpu::forward_kinematics(ctx, q, poses);
  }
  void world_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) override {
    KernelScope t(profiler_, "world_collision");
    planner::cpu::world_collision(ctx, world, p);
  }
  void swept_collision(const KernelContext& ctx, WorldView world, const CollisionParams& p) override {
    KernelScope t(profiler_, "swept_collision");
    planner::cpu::swept_collision(ctx, world, p);
  }
  void self_collision(const KernelContext& ctx, const SelfCollisionParams& p) override {
    KernelScope t(profiler_, "self_collision");
    planner::cpu::self_collision(ctx, p);
  }
  void gradient_sum(const KernelContext& ctx, core::Tensor world, float* sphere_cost) override {
    KernelScope t(profiler_, "gradient_sum");
    planner::cpu::gradient_sum(ctx, world, sphere_cost);
  }
  void pose_cost(const KernelContext& ctx, const Transform* poses, const PoseParams& p, float* cost,
                 float* grad) override {
    KernelScope t(profiler_, "pose_cost");
    planner::cpu::pose_cost(ctx, poses, p, cost, grad);
  }
  void limit_cost(const KernelContext& ctx, const float* q, const LimitParams& p, float* cost,
                  float* grad_q) override {
    KernelScope t(profiler_, "limit_cost");
    planner::cpu::limit_cost(ctx, q, p, cost, grad_q);
  }
  void backward_kinematics(const KernelContext& ctx, const Transform* poses, const float* pose_grad, float* grad_q,
                           bool accumulate) override {
    KernelScope t(profiler_, "backward_kinematics");
    planner::cpu::backward_kinematics(ctx, poses, pose_grad, grad_q, accumulate);
  }

  void lbfgs_direction(const LbfgsView& v, const LineSearch& ls) override {
    KernelScope t(profiler_, "lbfgs_direction");
    cpu::lbfgs_direction(v, ls);
  }
  void lbfgs_candidates(const LbfgsView& v, const LineSearch& ls, float* q) override {
    KernelScope t(profiler_, "lbfgs_candidates");
    cpu::lbfgs_candidates(v, ls, q);
  }
  void smoothness(const SmoothnessParams& sp, int candidates, const float* q, float* grad, float* cost) override {
    KernelScope t(profiler_, "smoothness");
    cpu::smoothness(sp, candidates, q, grad, cost);
  }
  void candidate_reduce(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv,
                        const ReduceInputs& in) override {
    KernelScope t(profiler_, "candidate_reduce");
    cpu::candidate_reduce(v, ls, cv, in);
  }
  void line_search_select(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, bool first) override {
    KernelScope t(profiler_, "line_search_select");
    cpu::line_search_select(v, ls, cv, first);
  }
  Profiler& profiler() override { return profiler_; }

 private:
  SteadyClock clock_;
  Profiler profiler_;
};

}  // namespace

std::unique_ptr<MotionBackend> make_cpu_motion_backend() { return std::make_unique<CpuMotionBackend>(); }

std::unique_ptr<MotionBackend> make_motion_backend(const std::string& name) {
  if (name == "cpu") return make_cpu_motion_backend();
  if (name == "cuda") return make_cuda_motion_backend(0);
  throw ConfigError("backend \"" + name + "\" unknown (expected cpu or cuda)");
}

}  // namespace vapr::planner::motion
