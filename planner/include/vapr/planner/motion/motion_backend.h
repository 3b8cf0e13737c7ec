// The backend the motion planner runs on: the KernelBackend (the cost kernels) plus the
// motion kernels (L-BFGS, line search, smoothness), all on one stream, with a profiler that
// times every kernel call per phase.
//
// One implementation serves both devices (device_motion_backend.h). On the GPU it owns its
// stream and launches the cost kernels (vapr/planner/cuda/cuda_kernels.h) and the motion kernels
// on it, so the optimiser's kernels and the cost kernels are ordered without host
// synchronisation. Timing: CUDA events around each call on the GPU, steady_clock on the CPU;
// events are resolved only when the profile is taken.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "vapr/planner/backend.h"
#include "vapr/planner/motion/motion_launchers.h"
#include "vapr/core/kernels.h"
#include "vapr/core/trace.h"

namespace vapr::planner::motion {

struct KernelStat {
  long calls = 0;
  double ms = 0;
};

struct PhaseStat {
  long count = 0;  ///< times the phase ran
  double ms = 0;   ///< total time between its begin and end markers
  std::map<std::string, KernelStat> kernels;
};

/// Per-phase times and per-kernel times and call counts, accumulated until taken.
using Profile = std::map<std::string, PhaseStat>;

/// What a kernel call touches, for trace capture. A null ctx marks a motion kernel (L-BFGS,
/// line search, smoothness), which touches none of the five tensors.
struct KernelCall {
  const KernelContext* ctx = nullptr;
  core::Tensor world = core::Tensor::kClosestPt;  ///< gradient_sum: the collision tensor it reads
  bool pose_grad = false;                         ///< backward_kinematics: reads a pose gradient
  bool accumulate = false;                        ///< backward_kinematics: adds into grad_q
  LaunchShape shape;                              ///< the CUDA backend sets it after the launch

  /// A cost kernel's call on `ctx`.
  static KernelCall cost(const KernelContext& ctx, core::Tensor world = core::Tensor::kClosestPt,
                         bool pose_grad = false, bool accumulate = false) {
    KernelCall c;
    c.ctx = &ctx;
    c.world = world;
    c.pose_grad = pose_grad;
    c.accumulate = accumulate;
    return c;
  }
};

/// Markers in the backend's time line (events on the GPU, clock readings on the CPU).
class Clock {
 public:
  virtual ~Clock() = default;
  virtual int record() = 0;
  /// Waits for every recorded marker; then elapsed_ms may be read.
  virtual void wait() = 0;
  virtual double elapsed_ms(int from, int to) = 0;
  /// Forgets every marker (their slots are reused).
  virtual void reset() = 0;
};

class Profiler {
 public:
  explicit Profiler(Clock& clock) : clock_(clock) {}
  void set_kernel_timing(bool on) { kernel_timing_ = on; }
  bool kernel_timing() const { return kernel_timing_; }
  void begin_phase(const std::string& name);
  void end_phase();
  const std::string& phase() const { return phase_; }
  /// Brackets one kernel call; a no-op for the timing when kernel timing is off (counted still).
  int kernel_begin();
  void kernel_end(core::Kernel kernel, int begin_marker, const KernelCall& call = {});
  /// Waits for the markers, folds them into totals and returns and clears them.
  Profile take();

  /// Trace capture: with a backend (which counts the tensors' non-zero values, synchronising
  /// after each kernel), every kernel call becomes a trace record; nullptr turns it off.
  /// Capture times each call, so it turns kernel timing on.
  void set_capture(KernelBackend* backend);
  bool capturing() const { return capture_ != nullptr; }
  /// The planner's attempt and L-BFGS iteration, recorded with each call (the iteration counts
  /// from 0 at every begin_phase).
  void set_attempt(int attempt) { attempt_ = attempt; }
  void next_iteration() { ++iteration_; }
  /// The records captured so far, times resolved by the last take(); clears them.
  std::vector<core::KernelInvocation> take_trace();
  /// While capturing: the L-BFGS pairs held per seed (mean) for the record of the last call.
  void annotate_lbfgs_pairs(double mean_pairs);
  /// Called, while capturing, for each tensor a cost kernel writes, after the call finished
  /// (so the tensor may be read back): the record so far, the call's context, the tensor.
  using TensorSampler = std::function<void(const core::KernelInvocation&, const KernelContext&, core::Tensor)>;
  void set_tensor_sampler(TensorSampler sampler) { sampler_ = std::move(sampler); }

 private:
  struct Pending {
    std::string phase, kernel;
    int from, to;
    long record = -1;  ///< index into records_ when captured
  };
  core::KernelInvocation describe(core::Kernel kernel, const KernelCall& call);
  Clock& clock_;
  bool kernel_timing_ = true;
  std::string phase_ = "other";
  int phase_begin_ = -1;
  std::vector<Pending> pending_;
  Profile totals_;
  KernelBackend* capture_ = nullptr;
  int attempt_ = 0, iteration_ = 0;
  std::vector<core::KernelInvocation> records_;
  TensorSampler sampler_;
  /// Last measured non-zero fraction of each tensor, for the calls that read it.
  double nonzero_[core::kTensorCount] = {1, 1, 1, 1, 1};
};

class MotionBackend : public KernelBackend {
 public:
  virtual void lbfgs_direction(const LbfgsView& v, const LineSearch& ls) = 0;
  virtual void lbfgs_candidates(const LbfgsView& v, const LineSearch& ls, float* q) = 0;
  virtual void smoothness(const SmoothnessParams& sp, int candidates, const float* q, float* grad, float* cost) = 0;
  virtual void candidate_reduce(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv,
                                const ReduceInputs& in) = 0;
  virtual void line_search_select(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, bool first) = 0;
  virtual Profiler& profiler() = 0;
};

std::unique_ptr<MotionBackend> make_cpu_motion_backend();
/// Throws vapr::Error when built without CUDA or when no GPU is present.
std::unique_ptr<MotionBackend> make_cuda_motion_backend(int device = 0);
/// "cpu" or "cuda"; throws ConfigError naming the value otherwise. `host_rank` is the
/// process's rank among the processes on its host (vapr/parallel/communicator.h; 0 for one
/// process): the CUDA backend takes device host_rank % (devices present), so the MPI ranks of
/// a host spread over its GPUs; the CPU backend ignores it.
std::unique_ptr<MotionBackend> make_motion_backend(const std::string& name, int host_rank = 0);

/// RAII bracket of one timed kernel call.
class KernelScope {
 public:
  KernelScope(Profiler& p, core::Kernel kernel, KernelCall call = {})
      : p_(p), kernel_(kernel), call_(call), marker_(p.kernel_begin()) {}
  ~KernelScope() { p_.kernel_end(kernel_, marker_, call_); }
  KernelScope(const KernelScope&) = delete;
  KernelScope& operator=(const KernelScope&) = delete;
  /// The launch shape the CUDA launcher used (recorded in captured traces).
  void launched(LaunchShape shape) { call_.shape = shape; }

 private:
  Profiler& p_;
  core::Kernel kernel_;
  KernelCall call_;
  int marker_;
};

}  // namespace vapr::planner::motion
