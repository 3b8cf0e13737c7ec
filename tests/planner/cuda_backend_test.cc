// The CUDA backend against the CPU backend and the format library. Skips without a GPU;
// scripts/gpu/run_planner_checks.sh runs it on the GPU machine (VAPR_FAKEQUANT_INPUTS sets the
// number of inputs per format of the fake-quant check; the script uses 2^28).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <thread>

#include "vapr/planner/kernels/quant_check.h"
#include "vapr/core/block_convert.h"
#include "vapr/planner/precision_plan.h"
#include "vapr/planner/motion/motion_backend.h"
#include "vapr/planner/workspace.h"
#include "tests/planner/test_support.h"

#if defined(VAPR_PLANNER_HAS_CUDA)
#include <cuda_runtime_api.h>

#include "vapr/planner/cuda/cuda_kernels.h"
#endif

namespace vapr::planner {
namespace {

using core::Tensor;

#define VAPR_REQUIRE_GPU()                                          \
  do {                                                              \
    if (cuda_device_count() == 0) GTEST_SKIP() << "no CUDA device"; \
  } while (0)

core::PrecisionConfig uniform_config(const core::FpFormat& f) { return {"u", {f, f, f, f, f}}; }

struct PipelineRun {
  std::vector<float> grad_q, sphere_cost, pose_cost;
  std::vector<Row4> tensors[kTensors];
  std::vector<uint8_t> bytes[kTensors];
};

PipelineRun run(KernelBackend& backend, int batch, int horizon, const PrecisionPlan& plan, bool swept) {
  const Robot& robot = test::panda();
  const MbmProblem& prob = test::problem("bookshelf_small_panda", 1);
  Workspace ws(backend, robot.model, batch, horizon);
  ws.set_world(world_boxes(prob));
  ws.set_shape(batch, horizon, plan);
  ws.upload_q(test::random_q(batch * horizon, 21));
  CostParams p;
  p.pose.goal = goal_transform(prob);
  p.collision.buffer = 0.02f;
  ws.evaluate(p, swept);
  PipelineRun r;
  r.grad_q = ws.download(ws.grad_q(), size_t(batch) * horizon * 7);
  r.sphere_cost = ws.download(ws.sphere_cost(), size_t(batch) * horizon);
  r.pose_cost = ws.download(ws.pose_cost(), size_t(batch) * horizon);
  for (int t = 0; t < kTensors; ++t) {
    r.tensors[t] = ws.download_rows(Tensor(t));
    r.bytes[t] = ws.download_bytes(Tensor(t));
  }
  return r;
}

double max_abs_diff(const std::vector<Row4>& a, const std::vector<Row4>& b) {
  double m = 0;
  for (size_t i = 0; i < a.size(); ++i)
    m = std::max({m, double(std::abs(a[i].x - b[i].x)), double(std::abs(a[i].y - b[i].y)),
                  double(std::abs(a[i].z - b[i].z)), double(std::abs(a[i].w - b[i].w))});
  return m;
}

TEST(CudaBackend, MatchesCpuBackendInFp32) {
  VAPR_REQUIRE_GPU();
  auto cpu = motion::make_cpu_motion_backend();
  auto gpu = motion::make_cuda_motion_backend();
  RecordProperty("device", gpu->name());
  for (const auto& [batch, horizon, swept] : {std::tuple{500, 1, false}, std::tuple{8, 32, true}}) {
    const PrecisionPlan plan =
        make_precision_plan(core::PrecisionConfig{}, StorageMode::kFakeQuant, batch, horizon, test::panda().spheres());
    const PipelineRun a = run(*cpu, batch, horizon, plan, swept);
    const PipelineRun b = run(*gpu, batch, horizon, plan, swept);
    // Stated tolerances: sphere positions 2 um (sinf/cosf and FMA differ), gradient rows and
    // joint gradients 1e-3 relative to their largest entry.
    const double d_sph = max_abs_diff(a.tensors[0], b.tensors[0]);
    EXPECT_LT(d_sph, 2e-6) << "out_spheres";
    for (int t = 1; t < kTensors; ++t) {
      double scale = 1e-6;
      for (const Row4& r : a.tensors[t])
        scale = std::max({scale, double(std::abs(r.x)), double(std::abs(r.y)), double(std::abs(r.z))});
      EXPECT_LT(max_abs_diff(a.tensors[t], b.tensors[t]), 1e-3 * scale) << core::kTensorNames[t];
    }
    double gscale = 1e-6, gdiff = 0;
    for (size_t i = 0; i < a.grad_q.size(); ++i) {
      gscale = std::max(gscale, double(std::abs(a.grad_q[i])));
      gdiff = std::max(gdiff, double(std::abs(a.grad_q[i] - b.grad_q[i])));
    }
    EXPECT_LT(gdiff, 1e-3 * gscale) << "grad_q";
    RecordProperty("max_out_spheres_diff_m_B" + std::to_string(batch) + "_H" + std::to_string(horizon),
                   std::to_string(d_sph));
    RecordProperty("max_grad_q_rel_diff_B" + std::to_string(batch) + "_H" + std::to_string(horizon),
                   std::to_string(gdiff / gscale));
  }
}

TEST(CudaBackend, GradientSumIsBitExactWithCpu) {
  VAPR_REQUIRE_GPU();
  // Identical inputs (the CPU's closest_pt and out_vec uploaded) give identical bits: the sum is
  // plain FP32 additions in the same order on both.
  auto cpu = motion::make_cpu_motion_backend();
  auto gpu = motion::make_cuda_motion_backend();
  const Robot& robot = test::panda();
  constexpr int kBatch = 300;
  const PrecisionPlan plan =
      make_precision_plan(uniform_config(core::kFp16), StorageMode::kNative, kBatch, 1, robot.spheres());
  Workspace wc(*cpu, robot.model, kBatch, 1), wg(*gpu, robot.model, kBatch, 1);
  wc.set_world(world_boxes(test::problem("cage_panda", 3)));
  wc.set_shape(kBatch, 1, plan);
  wg.set_shape(kBatch, 1, plan);
  wc.upload_q(test::random_q(kBatch, 4));
  wc.evaluate({}, false);
  for (Tensor t : {Tensor::kClosestPt, Tensor::kOutVec}) {
    const std::vector<uint8_t> bytes = wc.download_bytes(t);
    gpu->upload(wg.tensor(t), bytes.data(), bytes.size());
  }
  gpu->gradient_sum(wg.context(), Tensor::kClosestPt, wg.sphere_cost());
  EXPECT_EQ(wc.download_bytes(Tensor::kGradOutSpheres), wg.download_bytes(Tensor::kGradOutSpheres));
  EXPECT_EQ(wc.download(wc.sphere_cost(), kBatch), wg.download(wg.sphere_cost(), kBatch));
}

TEST(CudaBackend, NativeStorageEqualsFakeQuantThroughThePipeline) {
  VAPR_REQUIRE_GPU();
  auto gpu = motion::make_cuda_motion_backend();
  const int spheres = test::panda().spheres();
  for (const core::FpFormat& f : {core::kFp16, core::kE4M3Fn, core::kE5M2}) {
    for (const auto& [batch, horizon, swept] : {std::tuple{400, 1, false}, std::tuple{6, 32, true}}) {
      const PipelineRun native =
          run(*gpu, batch, horizon,
              make_precision_plan(uniform_config(f), StorageMode::kNative, batch, horizon, spheres), swept);
      const PipelineRun fake =
          run(*gpu, batch, horizon,
              make_precision_plan(uniform_config(f), StorageMode::kFakeQuant, batch, horizon, spheres), swept);
      for (int t = 0; t < kTensors; ++t) {
        ASSERT_EQ(native.tensors[t].size(), fake.tensors[t].size());
        for (size_t i = 0; i < native.tensors[t].size(); ++i) {
          const Row4 &a = native.tensors[t][i], &b = fake.tensors[t][i];
          ASSERT_TRUE(a.x == b.x && a.y == b.y && a.z == b.z && a.w == b.w)
              << core::kTensorNames[t] << " row " << i << " format E" << int(f.exp_bits) << "M" << int(f.man_bits);
        }
        EXPECT_LT(native.bytes[t].size(), fake.bytes[t].size());
      }
      EXPECT_EQ(native.grad_q, fake.grad_q);
    }
  }
}

#if defined(VAPR_PLANNER_HAS_CUDA)
uint64_t env_count(const char* name, uint64_t fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::strtoull(v, nullptr, 0) : fallback;
}

// Block formats on every tensor: the GPU's MX blocks are MX blocks (re-quantising one changes
// no bit, which an FP32 block almost never survives), and every tensor, NVFP4's included,
// agrees with the CPU's but where the two backends' FP32 inputs differ (sinf/cosf, FMA) near a
// rounding boundary.
TEST(CudaBackend, BlockFormatsRoundEveryBlockAsTheCpuDoes) {
  VAPR_REQUIRE_GPU();
  auto cpu = motion::make_cpu_motion_backend();
  auto gpu = motion::make_cuda_motion_backend();
  const core::BlockFormat formats[kTensors] = {core::kMxfp8E4M3, core::kMxfp6E3M2, core::kMxfp6E2M3, core::kMxfp4,
                                               core::kNvfp4};
  core::PrecisionConfig config;
  config.name = "mx";
  for (int t = 0; t < kTensors; ++t) {
    config.formats[t] = formats[t].element;
    config.blocks[t] = formats[t];
  }
  constexpr int kBatch = 16, kHorizon = 8;
  const PrecisionPlan plan =
      make_precision_plan(config, StorageMode::kFakeQuant, kBatch, kHorizon, test::panda().spheres());
  const PipelineRun a = run(*cpu, kBatch, kHorizon, plan, true);
  const PipelineRun b = run(*gpu, kBatch, kHorizon, plan, true);
  for (int t = 0; t < kTensors; ++t) {
    std::vector<float> values;
    for (const Row4& r : b.tensors[t]) values.insert(values.end(), {r.x, r.y, r.z, r.w});
    size_t same = 0, total = 0;
    for (size_t i = 0; i < values.size() && !formats[t].has_tensor_scale(); i += 32) {
      const int n = static_cast<int>(std::min<size_t>(32, values.size() - i));
      std::vector<float> again(values.begin() + i, values.begin() + i + n);
      uint32_t codes[32];
      const uint32_t scale = core::mx_encode_block(again.data(), n, formats[t].element, codes);
      core::mx_decode_block(scale, codes, n, formats[t].element, again.data());
      for (int j = 0; j < n; ++j)
        ASSERT_EQ(core::detail::bits_from_float(again[j]), core::detail::bits_from_float(values[i + j]))
            << core::kTensorNames[t] << " value " << i + j;
    }
    for (size_t i = 0; i < a.tensors[t].size(); ++i) {
      const Row4 &x = a.tensors[t][i], &y = b.tensors[t][i];
      same += (x.x == y.x) + (x.y == y.y) + (x.z == y.z) + (x.w == y.w);
      total += 4;
    }
    EXPECT_GT(double(same) / double(total), 0.99) << core::kTensorNames[t];
    RecordProperty("same_as_cpu_" + std::string(core::kTensorNames[t]), std::to_string(double(same) / double(total)));
  }
}

TEST(CudaBackend, FakeQuantEqualsFormatLibrary) {
  VAPR_REQUIRE_GPU();
  const uint64_t count = env_count("VAPR_FAKEQUANT_INPUTS", uint64_t{1} << 22);
  const int shift = count >= (uint64_t{1} << 32) ? 0 : 32 - [&] {
    int b = 0;
    while ((uint64_t{1} << b) < count) ++b;
    return b;
  }();
  constexpr uint64_t kChunk = 1 << 16;
  const uint64_t chunks = (count + kChunk - 1) / kChunk;
  uint64_t* dev = nullptr;
  auto gpu = motion::make_cuda_motion_backend();
  dev = static_cast<uint64_t*>(gpu->allocate(chunks * sizeof(uint64_t)));
  std::vector<core::NamedFormat> formats(core::kCatalog.begin(), core::kCatalog.end());
  formats.insert(formats.end(), core::kPresets.begin(), core::kPresets.end());
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  for (const core::NamedFormat& f : formats) {
    cuda::fake_quantize_checksums(count, shift, kChunk, f.format, dev, nullptr);
    std::vector<uint64_t> got(chunks), want(chunks, 0);
    gpu->synchronize();
    cudaDeviceSynchronize();
    gpu->download(got.data(), dev, chunks * sizeof(uint64_t));
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t)
      pool.emplace_back([&, t] {
        for (uint64_t c = t; c < chunks; c += threads) {
          uint64_t acc = 0;
          for (uint64_t i = c * kChunk; i < std::min(count, (c + 1) * kChunk); ++i)
            acc += quant_check_term(i, quant_check_output(quant_check_input(i, shift), f.format));
          want[c] = acc;
        }
      });
    for (auto& th : pool) th.join();
    uint64_t bad = 0, first_bad = chunks;
    for (uint64_t c = 0; c < chunks; ++c)
      if (got[c] != want[c]) {
        ++bad;
        first_bad = std::min(first_bad, c);
      }
    EXPECT_EQ(bad, 0u) << f.name << ": " << bad << " of " << chunks << " chunks differ, first chunk " << first_bad
                       << " (inputs from " << first_bad * kChunk << ")";
    RecordProperty(std::string("inputs_") + std::string(f.name), std::to_string(count));
  }
  gpu->release(dev);
}

TEST(CudaBackend, StorageRoundTripEqualsFakeQuant) {
  VAPR_REQUIRE_GPU();
  auto gpu = motion::make_cuda_motion_backend();
  constexpr int kRows = 1 << 22;
  std::mt19937 gen(9);
  std::vector<float> in(size_t(kRows) * 4);
  for (float& v : in) {
    const float f = core::detail::float_from_bits(gen());
    v = std::isfinite(f) ? f : std::ldexp(std::uniform_real_distribution<float>(-2.f, 2.f)(gen), int(gen() % 50) - 30);
  }
  float* din = static_cast<float*>(gpu->allocate(in.size() * 4));
  float* dout = static_cast<float*>(gpu->allocate(in.size() * 4));
  gpu->upload(din, in.data(), in.size() * 4);
  for (Storage s : {Storage::kFp16, Storage::kFp8E4M3, Storage::kFp8E5M2}) {
    cuda::storage_round_trip(din, dout, kRows, s, nullptr);
    cudaDeviceSynchronize();
    std::vector<float> out(in.size());
    gpu->download(out.data(), dout, out.size() * 4);
    size_t bad = 0;
    for (size_t i = 0; i < in.size(); ++i) {
      const float want = core::round_trip(in[i], native_format(s));
      bad += core::detail::bits_from_float(out[i]) != core::detail::bits_from_float(want);
    }
    EXPECT_EQ(bad, 0u) << "storage " << int(s);
  }
  gpu->release(din);
  gpu->release(dout);
}
#endif

}  // namespace
}  // namespace vapr::planner
