// The profiler and the backend factory (motion_backend.h); the backend itself is
// device_motion_backend.h, made for each device in cpu/ and cuda/.
#include "vapr/planner/motion/motion_backend.h"

#include <algorithm>

#include "vapr/core/error.h"

namespace vapr::planner::motion {

void Profiler::begin_phase(const std::string& name) {
  if (phase_begin_ >= 0) end_phase();
  phase_ = name;
  phase_begin_ = clock_.record();
  iteration_ = 0;
}

void Profiler::end_phase() {
  if (phase_begin_ < 0) return;
  pending_.push_back({phase_, "", phase_begin_, clock_.record()});
  phase_begin_ = -1;
  phase_ = "other";
}

int Profiler::kernel_begin() { return kernel_timing_ ? clock_.record() : -1; }

void Profiler::kernel_end(core::Kernel kernel, int begin_marker, const KernelCall& call) {
  const char* name = core::kernel_name(kernel);
  if (begin_marker < 0) {
    ++totals_[phase_].kernels[name].calls;
    return;
  }
  pending_.push_back({phase_, name, begin_marker, clock_.record()});
  if (capture_ != nullptr) {
    pending_.back().record = static_cast<long>(records_.size());
    records_.push_back(describe(kernel, call));
  }
}

void Profiler::set_capture(KernelBackend* backend) {
  capture_ = backend;
  if (backend != nullptr) kernel_timing_ = true;
}

void Profiler::annotate_lbfgs_pairs(double mean_pairs) {
  if (capture_ != nullptr && !records_.empty()) records_.back().lbfgs_pairs = mean_pairs;
}

std::vector<core::KernelInvocation> Profiler::take_trace() {
  std::vector<core::KernelInvocation> out;
  out.swap(records_);
  return out;
}

namespace {

struct TensorUse {
  core::Tensor tensor;
  core::Access access;
};

// The five tensors each cost kernel reads and writes (the kernel order of vapr/planner/backend.h).
std::vector<TensorUse> tensor_uses(core::Kernel kernel, core::Tensor world) {
  using core::Access;
  using K = core::Kernel;
  using T = core::Tensor;
  switch (kernel) {
    case K::kForwardKinematics: return {{T::kOutSpheres, Access::kWrite}};
    case K::kWorldCollision: return {{T::kOutSpheres, Access::kRead}, {T::kClosestPt, Access::kWrite}};
    case K::kSweptCollision: return {{T::kOutSpheres, Access::kRead}, {T::kClosestPtSwept, Access::kWrite}};
    case K::kSelfCollision: return {{T::kOutSpheres, Access::kRead}, {T::kOutVec, Access::kWrite}};
    case K::kGradientSum:
      return {{world, Access::kRead}, {T::kOutVec, Access::kRead}, {T::kGradOutSpheres, Access::kWrite}};
    case K::kBackwardKinematics: return {{T::kGradOutSpheres, Access::kRead}};
    default: return {};
  }
}

}  // namespace

// One record of a kernel call: its tensors' elements and stored bytes from the precision
// plan (per batch slice), the non-zero fraction of what it writes (counted on the backend,
// after the call's end marker so the count is not timed), and the other buffers' bytes from
// their shapes (joint angles, frames, costs; the world's few boxes are left out).
core::KernelInvocation Profiler::describe(core::Kernel kernel, const KernelCall& call) {
  core::KernelInvocation k;
  k.kernel = core::kernel_name(kernel);
  k.phase = core::phase_from_name(phase_).value_or(core::Phase::kOther);
  k.attempt = static_cast<uint32_t>(attempt_);
  k.iteration = static_cast<uint32_t>(iteration_);
  if (call.shape.grid != 0) {
    k.grid = {call.shape.grid, 1, 1};
    k.block = {call.shape.block, 1, 1};
  }
  if (call.ctx == nullptr) return k;
  const KernelContext& ctx = *call.ctx;
  const PrecisionPlan& plan = ctx.plan;
  const uint64_t items = static_cast<uint64_t>(ctx.items());
  const uint64_t dof = static_cast<uint64_t>(ctx.model.dof);
  const uint64_t frames = items * (dof + 1) * sizeof(Transform);
  switch (kernel) {
    case core::Kernel::kForwardKinematics:
      k.other_read_bytes = items * dof * 4;
      k.other_write_bytes = frames;
      break;
    case core::Kernel::kGradientSum: k.other_write_bytes = items * 4; break;
    case core::Kernel::kPoseCost:
      k.other_read_bytes = items * sizeof(Transform);
      k.other_write_bytes = items * (1 + 6) * 4;
      break;
    case core::Kernel::kLimitCost:
      k.other_read_bytes = items * dof * 4;
      k.other_write_bytes = items * (1 + dof) * 4;
      break;
    case core::Kernel::kBackwardKinematics:
      k.other_read_bytes = frames + (call.pose_grad ? items * 6 * 4 : 0) + (call.accumulate ? items * dof * 4 : 0);
      k.other_write_bytes = items * dof * 4;
      break;
    default: break;
  }
  for (const TensorUse& use : tensor_uses(kernel, call.world)) {
    const int t = static_cast<int>(use.tensor);
    const uint64_t rows_per_b = plan.rows_per_batch[t] > 0
                                    ? static_cast<uint64_t>(plan.rows_per_batch[t])
                                    : static_cast<uint64_t>(ctx.horizon) * static_cast<uint64_t>(ctx.model.spheres);
    core::TensorAccess a;
    a.tensor = use.tensor;
    a.access = use.access;
    uint64_t nonzero = 0;
    const bool count = use.access == core::Access::kWrite && ctx.tensors.data[t] != nullptr;
    for (int slice = 0; slice < plan.slice_count; ++slice) {
      const int first = slice * plan.batch_per_slice;
      const int last = slice + 1 == plan.slice_count ? ctx.batch : std::min(ctx.batch, first + plan.batch_per_slice);
      if (last <= first) continue;
      const uint64_t rows = static_cast<uint64_t>(last - first) * rows_per_b;
      const int row_bytes = planner::row_bytes(plan.codec[slice][t].storage);
      a.elements += rows * 4;
      a.bytes += rows * static_cast<uint64_t>(row_bytes);
      if (count) {
        if (slice == 0) capture_->synchronize();
        const auto* base = static_cast<const unsigned char*>(ctx.tensors.data[t]) + plan.offset[slice][t];
        nonzero += capture_->count_nonzero(base, rows * 4, row_bytes / 4);
      }
    }
    if (count && a.elements > 0) nonzero_[t] = static_cast<double>(nonzero) / static_cast<double>(a.elements);
    if (count && sampler_) sampler_(k, ctx, use.tensor);
    a.nonzero = nonzero_[t];
    k.tensors.push_back(a);
  }
  return k;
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
      if (p.record >= 0) records_[static_cast<size_t>(p.record)].time_us = ms * 1000.0;
    }
  }
  pending_.clear();
  clock_.reset();
  Profile out;
  out.swap(totals_);
  return out;
}

std::unique_ptr<MotionBackend> make_motion_backend(const std::string& name, int host_rank) {
  if (name == "cpu") return make_cpu_motion_backend();
  if (name == "cuda") {
    const int devices = cuda_device_count();
    return make_cuda_motion_backend(devices > 0 ? host_rank % devices : 0);  // none: its own error
  }
  throw ConfigError("backend \"" + name + "\" unknown (expected cpu or cuda)");
}

}  // namespace vapr::planner::motion
