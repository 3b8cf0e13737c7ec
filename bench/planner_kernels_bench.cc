// Planner kernel benchmarks: time per kernel against batch size (IK: B seeds x 1 step; TO:
// B seeds x 32 steps) for FP32, fake-quant E4M3 and real FP16 / FP8-E4M3 storage of all five
// tensors, with the bytes each launch moves and the bandwidth that implies, and the device's
// own copy bandwidth for comparison. Runs on the GPU when one is present, else on the CPU
// backend with small batches only.
//
// Timing: each iteration launches the kernel kLaunches times back to back on the backend's
// stream and synchronises; the reported time is the wall time divided by kLaunches (so launch
// overhead overlaps execution, as in a planner's kernel sequence).
#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>
#include <random>

#include "vapr/planner/motion/motion_backend.h"
#include "vapr/planner/precision_plan.h"
#include "vapr/planner/robot.h"
#include "vapr/planner/workspace.h"
#include "vapr/planner/world.h"
#include "vapr/core/data_dir.h"

namespace vapr::planner {
namespace {

constexpr int kLaunches = 20;
constexpr int kHorizon = 32;

enum class Kernel { kFk, kWorld, kSwept, kSelf, kGradSum, kBackward, kPose, kLimit };
const char* kernel_name(Kernel k) {
  switch (k) {
    case Kernel::kFk: return "fk";
    case Kernel::kWorld: return "world_collision";
    case Kernel::kSwept: return "swept_collision";
    case Kernel::kSelf: return "self_collision";
    case Kernel::kGradSum: return "gradient_sum";
    case Kernel::kBackward: return "backward_kinematics";
    case Kernel::kPose: return "pose_cost";
    case Kernel::kLimit: return "limit_cost";
  }
  return "?";
}

struct Precision {
  const char* name;
  core::FpFormat format;
  StorageMode mode;
};
const Precision kPrecisions[] = {{"fp32", core::kFp32, StorageMode::kFakeQuant},
                                 {"fake_e4m3", core::kE4M3Fn, StorageMode::kFakeQuant},
                                 {"fp16_storage", core::kFp16, StorageMode::kNative},
                                 {"fp8_e4m3_storage", core::kE4M3Fn, StorageMode::kNative}};

struct Shared {
  Robot robot = load_default_robot();
  MbmProblem problem = [] {
    for (const MbmProblem& p : load_mbm(vapr::data_dir() / "mbm" / "mb_set.json"))
      if (p.set == "bookshelf_small_panda" && p.index == 1) return p;
    throw std::runtime_error("problem not found");
  }();
  // The planner's own backend, its per-call timing off: the benchmark times the launches itself.
  std::unique_ptr<motion::MotionBackend> backend = [] {
    auto b = motion::make_motion_backend(cuda_device_count() > 0 ? "cuda" : "cpu");
    b->profiler().set_kernel_timing(false);
    return b;
  }();
};
Shared& shared() {
  static Shared s;
  return s;
}

uint64_t bytes_moved(Kernel k, const PrecisionPlan& plan, uint64_t items) {
  auto tb = [&](core::Tensor t) { return plan.bytes[static_cast<int>(t)]; };
  using core::Tensor;
  const uint64_t q = items * 7 * 4, poses = items * 8 * sizeof(Transform);
  switch (k) {
    case Kernel::kFk: return q + poses + tb(Tensor::kOutSpheres);
    case Kernel::kWorld: return tb(Tensor::kOutSpheres) + tb(Tensor::kClosestPt);
    case Kernel::kSwept: return tb(Tensor::kOutSpheres) + tb(Tensor::kClosestPtSwept);
    case Kernel::kSelf: return tb(Tensor::kOutSpheres) + tb(Tensor::kOutVec);
    case Kernel::kGradSum:
      return tb(Tensor::kClosestPt) + tb(Tensor::kOutVec) + tb(Tensor::kGradOutSpheres) + items * 4;
    case Kernel::kBackward: return tb(Tensor::kGradOutSpheres) + poses + items * 6 * 4 + 2 * q;
    case Kernel::kPose: return items * sizeof(Transform) + items * 7 * 4;
    case Kernel::kLimit: return 2 * q + items * 4;
  }
  return 0;
}

void run_kernel(benchmark::State& state, Kernel kernel, int batch, int horizon, Precision prec) {
  Shared& s = shared();
  KernelBackend& be = *s.backend;
  Workspace ws(be, s.robot.model, batch, horizon);
  ws.set_world(world_boxes(s.problem));
  const core::PrecisionConfig cfg{prec.name, {prec.format, prec.format, prec.format, prec.format, prec.format}};
  ws.set_shape(batch, horizon, make_precision_plan(cfg, prec.mode, batch, horizon, s.robot.spheres()));
  std::mt19937 gen(1);
  std::vector<float> q;
  for (int i = 0; i < batch * horizon; ++i)
    for (int j = 0; j < 7; ++j)
      q.push_back(float(std::uniform_real_distribution<double>(s.robot.lower[j], s.robot.upper[j])(gen)));
  ws.upload_q(q);
  CostParams p;
  p.pose.goal = goal_transform(s.problem);
  ws.evaluate(p, horizon > 1);  // fills every tensor
  be.synchronize();
  const KernelContext ctx = ws.context();
  auto launch = [&] {
    switch (kernel) {
      case Kernel::kFk: be.forward_kinematics(ctx, ws.q(), ws.poses()); break;
      case Kernel::kWorld: be.world_collision(ctx, ws.world(), p.collision); break;
      case Kernel::kSwept: be.swept_collision(ctx, ws.world(), p.collision); break;
      case Kernel::kSelf: be.self_collision(ctx, p.self); break;
      case Kernel::kGradSum: be.gradient_sum(ctx, core::Tensor::kClosestPt, ws.sphere_cost()); break;
      case Kernel::kBackward: be.backward_kinematics(ctx, ws.poses(), ws.pose_grad(), ws.grad_q(), false); break;
      case Kernel::kPose: be.pose_cost(ctx, ws.poses(), p.pose, ws.pose_cost(), ws.pose_grad()); break;
      case Kernel::kLimit: be.limit_cost(ctx, ws.q(), p.limits, ws.limit_cost(), ws.grad_q()); break;
    }
  };
  launch();
  be.synchronize();
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < kLaunches; ++i) launch();
    be.synchronize();
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / kLaunches);
  }
  const uint64_t bytes = bytes_moved(kernel, ws.plan(), uint64_t(batch) * horizon);
  state.counters["bytes"] = double(bytes);
  state.counters["bandwidth"] =
      benchmark::Counter(double(bytes), benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
  state.counters["batch"] = batch;
  state.counters["horizon"] = horizon;
  state.SetLabel(be.name());
}

void copy_bandwidth(benchmark::State& state) {
  KernelBackend& be = *shared().backend;
  const size_t bytes = be.is_device() ? (size_t{1} << 30) : (size_t{1} << 26);
  void* a = be.allocate(bytes);
  void* b = be.allocate(bytes);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    be.copy(b, a, bytes);
    be.synchronize();
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  // A copy reads and writes every byte.
  state.counters["bytes"] = double(2 * bytes);
  state.counters["bandwidth"] =
      benchmark::Counter(double(2 * bytes), benchmark::Counter::kIsIterationInvariantRate, benchmark::Counter::kIs1000);
  state.SetLabel(be.name());
  be.release(a);
  be.release(b);
}

void register_all() {
  const bool gpu = cuda_device_count() > 0;
  const std::vector<int> ik = gpu ? std::vector<int>{100, 400, 1000, 2000, 4000, 8000} : std::vector<int>{100};
  const std::vector<int> to = gpu ? std::vector<int>{2, 10, 20, 50, 100} : std::vector<int>{2};
  benchmark::RegisterBenchmark("copy_bandwidth", copy_bandwidth)->UseManualTime()->Unit(benchmark::kMicrosecond);
  for (const Precision& prec : kPrecisions) {
    for (Kernel k : {Kernel::kFk, Kernel::kWorld, Kernel::kSelf, Kernel::kGradSum, Kernel::kBackward, Kernel::kPose,
                     Kernel::kLimit})
      for (int b : ik)
        benchmark::RegisterBenchmark(
            (std::string("ik/") + kernel_name(k) + "/" + prec.name + "/B" + std::to_string(b)).c_str(),
            [k, b, prec](benchmark::State& st) { run_kernel(st, k, b, 1, prec); })
            ->UseManualTime()
            ->MinTime(0.05)
            ->Unit(benchmark::kMicrosecond);
    for (Kernel k : {Kernel::kFk, Kernel::kSwept, Kernel::kSelf, Kernel::kGradSum, Kernel::kBackward})
      for (int b : to)
        benchmark::RegisterBenchmark(
            (std::string("to/") + kernel_name(k) + "/" + prec.name + "/B" + std::to_string(b) + "xH32").c_str(),
            [k, b, prec](benchmark::State& st) { run_kernel(st, k, b, kHorizon, prec); })
            ->UseManualTime()
            ->MinTime(0.05)
            ->Unit(benchmark::kMicrosecond);
  }
}

}  // namespace
}  // namespace vapr::planner

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  vapr::planner::register_all();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
