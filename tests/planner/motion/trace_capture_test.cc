// Trace capture on the CPU backend: every kernel call becomes a record with its phase,
// attempt, iteration, tensors (elements, stored bytes, non-zero fraction); capture does not
// change what the planner computes; plan-bench writes one folded, valid trace per
// environment; and the backends' non-zero count ignores the sign of zero.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "vapr/planner/motion/lbfgs_solver.h"
#include "vapr/planner/motion/motion_planner.h"
#include "vapr/planner/motion/plan_bench.h"
#include "tests/planner/planner_data.h"
#include "vapr/core/catalog.h"
#include "vapr/core/data_dir.h"
#include "vapr/core/trace.h"

namespace vapr::planner::motion {
namespace {

using test::panda;

const MbmProblem& first_problem(const std::string& set) {
  for (const MbmProblem& p : test::mbm())
    if (p.set == set && !p.marked_skip()) return p;
  throw std::runtime_error("no problem in " + set);
}

PlannerOptions tiny_options() {
  PlannerOptions o;
  o.ik_seeds = 32;
  o.to_seeds = 2;
  o.ik_iterations = 40;
  o.to_iterations = 30;
  o.max_attempts = 1;
  o.geometric = false;
  return o;
}

const core::TensorAccess* find_tensor(const core::KernelInvocation& k, core::Tensor t) {
  for (const core::TensorAccess& a : k.tensors)
    if (a.tensor == t) return &a;
  return nullptr;
}

TEST(TraceCapture, RecordsEveryCallWithItsTensorsAndDoesNotChangeThePlan) {
  const MbmProblem& p = first_problem("box_panda");
  auto backend = make_cpu_motion_backend();
  MotionPlanner plain(*backend, panda(), tiny_options());
  const PlanResult reference = plain.plan(p);

  MotionPlanner planner(*backend, panda(), tiny_options());
  backend->profiler().set_capture(backend.get());
  const PlanResult r = planner.plan(p);
  const std::vector<core::KernelInvocation> calls = backend->profiler().take_trace();
  backend->profiler().set_capture(nullptr);
  EXPECT_EQ(r.trajectory, reference.trajectory);
  EXPECT_EQ(r.success, reference.success);

  ASSERT_FALSE(calls.empty());
  long profiled = 0;
  for (const auto& [phase, stat] : r.profile)
    for (const auto& [kernel, ks] : stat.kernels) profiled += ks.calls;
  EXPECT_EQ(static_cast<long>(calls.size()), profiled);

  const int S = panda().spheres();
  ASSERT_GT(S, 0);
  std::set<uint32_t> ik_iterations;
  bool saw_ik_fk = false, saw_swept = false;
  double max_pairs = 0;
  for (const core::KernelInvocation& k : calls) {
    EXPECT_EQ(k.attempt, 0u);
    EXPECT_GE(k.time_us, 0.0);
    for (const core::TensorAccess& a : k.tensors) {
      EXPECT_EQ(a.bytes, a.elements * 4) << k.kernel;  // FP32: four bytes a value
      EXPECT_GE(a.nonzero, 0.0);
      EXPECT_LE(a.nonzero, 1.0);
    }
    if (k.phase == core::Phase::kIk) ik_iterations.insert(k.iteration);
    if (k.kernel == "forward_kinematics" && k.phase == core::Phase::kIk) {
      const core::TensorAccess* out = find_tensor(k, core::Tensor::kOutSpheres);
      ASSERT_NE(out, nullptr);
      EXPECT_EQ(out->access, core::Access::kWrite);
      // B = seeds x line-search points, H = 1, S spheres, 4 values a sphere.
      EXPECT_EQ(out->elements % (4u * S), 0u);
      EXPECT_GT(out->nonzero, 0.5);  // sphere centres and radii are mostly non-zero
      EXPECT_GT(k.other_read_bytes, 0u);
      saw_ik_fk = true;
    }
    if (k.kernel == "swept_collision") {
      EXPECT_EQ(k.phase, core::Phase::kTrajopt);
      EXPECT_NE(find_tensor(k, core::Tensor::kClosestPtSwept), nullptr);
      saw_swept = true;
    }
    if (k.kernel == "gradient_sum") {
      EXPECT_NE(find_tensor(k, core::Tensor::kGradOutSpheres), nullptr);
      EXPECT_NE(find_tensor(k, core::Tensor::kOutVec), nullptr);
    }
    // Only the direction records the curvature pairs its seeds held, within the largest history.
    EXPECT_EQ(k.lbfgs_pairs.has_value(), k.kernel == "lbfgs_direction") << k.kernel;
    if (k.lbfgs_pairs) {
      EXPECT_GE(*k.lbfgs_pairs, 0.0);
      EXPECT_LE(*k.lbfgs_pairs, static_cast<double>(kMaxHistory));
      max_pairs = std::max(max_pairs, *k.lbfgs_pairs);
    }
  }
  EXPECT_TRUE(saw_ik_fk);
  EXPECT_TRUE(saw_swept);
  EXPECT_GT(max_pairs, 1.0);             // the history fills as the optimiser runs
  EXPECT_GE(ik_iterations.size(), 41u);  // one per L-BFGS step (start + 40 iterations)

  // Folding keeps every invocation.
  core::Trace trace;
  trace.invocations = calls;
  const core::Trace folded = core::fold_iterations(trace);
  uint64_t count = 0;
  for (const core::KernelInvocation& k : folded.invocations) count += k.count();
  EXPECT_EQ(count, calls.size());
  EXPECT_LT(folded.invocations.size(), calls.size() / 4);
}

// Counts the tensor accesses of one planned problem at native FP16 storage by bytes per value.
std::pair<int, int> half_and_full_accesses(bool quantized_checks) {
  PlannerOptions o = tiny_options();
  o.precision = core::uniform_precision(core::kFp16, "fp16");
  o.storage = StorageMode::kNative;
  o.check_precision = quantized_checks;
  auto backend = make_cpu_motion_backend();
  MotionPlanner planner(*backend, panda(), o);
  backend->profiler().set_capture(backend.get());
  planner.plan(first_problem("box_panda"));
  const std::vector<core::KernelInvocation> calls = backend->profiler().take_trace();
  int half = 0, full = 0;
  for (const core::KernelInvocation& k : calls)
    for (const core::TensorAccess& a : k.tensors) {
      if (a.bytes == a.elements * 2)
        ++half;
      else if (a.bytes == a.elements * 4)
        ++full;
      else
        ADD_FAILURE() << k.kernel << ": " << a.bytes << " bytes for " << a.elements << " values";
    }
  return {half, full};
}

// The default: the precision applies to every read, the planner's own checks included.
TEST(TraceCapture, NativeFp16StorageHalvesEveryTensorAccess) {
  const auto [half, full] = half_and_full_accesses(true);
  EXPECT_GT(half, 0);
  EXPECT_EQ(full, 0);
}

// --checks fp32: the optimiser's calls store half precision, the feasibility checks FP32.
TEST(TraceCapture, Fp32ChecksKeepTheChecksAtFullWidth) {
  const auto [half, full] = half_and_full_accesses(false);
  EXPECT_GT(half, 10 * full);
  EXPECT_GT(full, 0);
}

TEST(TraceCapture, PlanBenchWritesOneValidFoldedTracePerEnvironment) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "vapr_trace_capture";
  std::filesystem::remove_all(dir);
  BenchOptions o;
  o.dataset = vapr::data_dir() / "mbm" / "mb_set.json";
  o.envs = {"box_panda"};
  o.problems = 1;
  o.planner = tiny_options();
  o.ik_seeds_override = 32;
  o.to_seeds_override = 2;
  o.progress = false;
  o.trace_dir = dir;
  o.dump_dir = dir / "dumps";
  o.dump_values = 256;
  o.command = "test";
  BenchRun run;
  o.runs = {run};
  const BenchReport report = run_plan_bench(o);
  ASSERT_EQ(report.records.size(), 1u);
  const std::filesystem::path file = dir / "box_panda_default_fp32.trace.json";
  ASSERT_TRUE(std::filesystem::exists(file));
  const core::Trace trace = core::read_trace(file);
  EXPECT_EQ(trace.source_field("storage"), "fp32");
  EXPECT_EQ(trace.source_field("env"), "box_panda");
  EXPECT_EQ(trace.source_field("ik_seeds"), "32");
  EXPECT_EQ(trace.source_field("problems"), "1");
  bool looped = false;
  for (const core::KernelInvocation& k : trace.invocations) looped = looped || k.loop_count > 1;
  EXPECT_TRUE(looped);

  // The tensor dump: samples of the tensors written at the first IK and TO steps, and one
  // output file per catalog format, each as long as the inputs.
  const std::filesystem::path dump = dir / "dumps" / "box_panda_default_fp32";
  std::ifstream manifest_file(dump / "manifest.json");
  ASSERT_TRUE(manifest_file.good());
  const nlohmann::json manifest = nlohmann::json::parse(manifest_file);
  EXPECT_EQ(manifest["schema"], "vapr.tensor-dump/1");
  std::set<std::string> sampled;
  for (const auto& seg : manifest["segments"]) {
    sampled.insert(seg["phase"].get<std::string>() + "/" + seg["tensor"].get<std::string>());
    EXPECT_EQ(seg["count"], 256);
  }
  EXPECT_TRUE(sampled.count("ik/out_spheres"));
  EXPECT_TRUE(sampled.count("ik/closest_pt"));
  EXPECT_TRUE(sampled.count("trajopt/closest_pt_swept"));
  EXPECT_TRUE(sampled.count("trajopt/grad_out_spheres"));
  const uint64_t values = manifest["values"].get<uint64_t>();
  EXPECT_EQ(values, 256u * sampled.size());
  EXPECT_EQ(std::filesystem::file_size(dump / "inputs.f32"), values * 4);
  EXPECT_EQ(manifest["formats"].size(), core::kCatalog.size());
  for (const auto& f : manifest["formats"])
    EXPECT_EQ(std::filesystem::file_size(dump / f["file"].get<std::string>()), values * 4);
  std::filesystem::remove_all(dir);
}

// A problem marked by a negative collision_buffer_ik (the published set's mark, which CuRobo's
// benchmark skips) is planned and judged like any other; --skip-marked restores the convention.
TEST(TraceCapture, MarkedProblemsArePlannedUnlessAskedToSkip) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "vapr_marked_problem";
  std::filesystem::create_directories(dir);
  std::ifstream in(vapr::data_dir() / "mbm" / "mb_set.json");
  nlohmann::json marked = {{"box_panda", {nlohmann::json::parse(in)["box_panda"][0]}}};
  marked["box_panda"][0]["collision_buffer_ik"] = -1.0;
  std::ofstream(dir / "marked.json") << marked.dump();
  BenchOptions o;
  o.dataset = dir / "marked.json";
  o.planner = tiny_options();
  o.ik_seeds_override = 32;
  o.to_seeds_override = 2;
  o.progress = false;
  BenchRun run;
  o.runs = {run};
  const BenchReport planned = run_plan_bench(o);
  ASSERT_EQ(planned.records.size(), 1u);
  EXPECT_FALSE(planned.records[0].skipped);
  EXPECT_GE(planned.records[0].attempts, 1);
  o.skip_marked = true;
  const BenchReport skipped = run_plan_bench(o);
  ASSERT_EQ(skipped.records.size(), 1u);
  EXPECT_TRUE(skipped.records[0].skipped);
  std::filesystem::remove_all(dir);
}

TEST(TraceCapture, NonzeroCountIgnoresTheSignOfZero) {
  auto backend = make_cpu_motion_backend();
  const float f32[] = {0.f, -0.f, 1.f, -2.f, 1e-40f};
  EXPECT_EQ(backend->count_nonzero(f32, 5, 4), 3u);
  const uint16_t f16[] = {0x0000, 0x8000, 0x3c00, 0x8001};
  EXPECT_EQ(backend->count_nonzero(f16, 4, 2), 2u);
  const uint8_t f8[] = {0x00, 0x80, 0x81, 0x7f, 0x80};
  EXPECT_EQ(backend->count_nonzero(f8, 5, 1), 2u);
}

}  // namespace
}  // namespace vapr::planner::motion
