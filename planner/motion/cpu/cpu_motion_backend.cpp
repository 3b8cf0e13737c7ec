// The CPU device of the motion backend (device_motion_backend.h): host memory, steady_clock
// markers, and the CPU launchers, which run each kernel at once and have no launch shape.
#include <chrono>
#include <vector>

#include "vapr/planner/cpu/cpu_kernels.h"
#include "vapr/planner/cpu/host_memory.h"
#include "vapr/planner/motion/device_motion_backend.h"

namespace vapr::planner::motion {
namespace {

class SteadyClock final : public Clock {
 public:
  template <class Memory>
  explicit SteadyClock(const Memory&) {}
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

struct CpuDevice {
  template <class Base>
  using Memory = planner::cpu::HostMemory<Base>;
  using Clock = SteadyClock;

  template <class M, class Launcher, class... Args>
  static LaunchShape launch(M&, Launcher launcher, const Args&... args) {
    launcher(args...);
    return {};
  }

  static constexpr auto forward_kinematics = &planner::cpu::forward_kinematics;
  static constexpr auto world_collision = &planner::cpu::world_collision;
  static constexpr auto swept_collision = &planner::cpu::swept_collision;
  static constexpr auto self_collision = &planner::cpu::self_collision;
  static constexpr auto gradient_sum = &planner::cpu::gradient_sum;
  static constexpr auto pose_cost = &planner::cpu::pose_cost;
  static constexpr auto limit_cost = &planner::cpu::limit_cost;
  static constexpr auto backward_kinematics = &planner::cpu::backward_kinematics;
  static constexpr auto lbfgs_direction = &cpu::lbfgs_direction;
  static constexpr auto lbfgs_candidates = &cpu::lbfgs_candidates;
  static constexpr auto smoothness = &cpu::smoothness;
  static constexpr auto candidate_reduce = &cpu::candidate_reduce;
  static constexpr auto line_search_select = &cpu::line_search_select;
};

}  // namespace

std::unique_ptr<MotionBackend> make_cpu_motion_backend() {
  return std::make_unique<DeviceMotionBackend<CpuDevice>>("cpu", 0);
}

}  // namespace vapr::planner::motion
