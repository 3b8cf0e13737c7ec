// The CUDA device of the motion backend (device_motion_backend.h): device memory on the
// backend's own stream, CUDA events from a pool as the profiler's markers, and the CUDA
// launchers, each given that stream and returning its launch shape.
#include <cuda_runtime_api.h>

#include <vector>

#include "vapr/planner/cuda/cuda_check.h"
#include "vapr/planner/cuda/cuda_kernels.h"
#include "vapr/planner/cuda/stream_memory.h"
#include "vapr/planner/motion/device_motion_backend.h"

namespace vapr::planner::motion {
namespace {

class EventClock final : public Clock {
 public:
  template <class Memory>
  explicit EventClock(const Memory& memory) : stream_(memory.stream()) {}
  ~EventClock() override {
    for (cudaEvent_t e : events_) cudaEventDestroy(e);
  }
  EventClock(const EventClock&) = delete;
  EventClock& operator=(const EventClock&) = delete;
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

struct CudaDevice {
  template <class Base>
  using Memory = planner::cuda::StreamMemory<Base>;
  using Clock = EventClock;

  template <class M, class Launcher, class... Args>
  static LaunchShape launch(M& memory, Launcher launcher, const Args&... args) {
    return launcher(args..., memory.stream());
  }

  static constexpr auto forward_kinematics = &planner::cuda::forward_kinematics;
  static constexpr auto world_collision = &planner::cuda::world_collision;
  static constexpr auto swept_collision = &planner::cuda::swept_collision;
  static constexpr auto self_collision = &planner::cuda::self_collision;
  static constexpr auto gradient_sum = &planner::cuda::gradient_sum;
  static constexpr auto pose_cost = &planner::cuda::pose_cost;
  static constexpr auto limit_cost = &planner::cuda::limit_cost;
  static constexpr auto backward_kinematics = &planner::cuda::backward_kinematics;
  static constexpr auto lbfgs_direction = &cuda::lbfgs_direction;
  static constexpr auto lbfgs_candidates = &cuda::lbfgs_candidates;
  static constexpr auto smoothness = &cuda::smoothness;
  static constexpr auto candidate_reduce = &cuda::candidate_reduce;
  static constexpr auto line_search_select = &cuda::line_search_select;
};

}  // namespace

std::unique_ptr<MotionBackend> make_cuda_motion_backend(int device) {
  if (cuda_device_count() <= device) throw vapr::Error("no CUDA device " + std::to_string(device) + " present");
  cudaDeviceProp prop{};
  VAPR_CUDA_CHECK(cudaGetDeviceProperties(&prop, device), "cudaGetDeviceProperties");
  return std::make_unique<DeviceMotionBackend<CudaDevice>>(std::string("cuda:") + prop.name, prop.multiProcessorCount,
                                                           device);
}

}  // namespace vapr::planner::motion
