// Model validation (gpu_model/validation.h): shapes are matched across an FP32 and a narrow
// trace, measured speedups come from the traces, predicted ones from the model, phase totals
// weight shapes by FP32 calls; shapes only one trace has are counted; the proxy comparison
// reads its files, predicts every width and rejects bad input naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "vapr/core/error.h"
#include "vapr/gpu_model/device_profile.h"
#include "vapr/gpu_model/validation.h"

namespace vapr::gpu_model {
namespace {

core::KernelInvocation call(const std::string& kernel, core::Phase phase, uint64_t elements, double us, uint32_t repeat,
                            core::Access access) {
  core::KernelInvocation k;
  k.kernel = kernel;
  k.phase = phase;
  k.time_us = us;
  k.repeat = repeat;
  k.grid = {static_cast<uint32_t>(elements / 256), 1, 1};
  k.tensors.push_back({core::Tensor::kOutSpheres, access, elements, elements * 4, 1.0});
  return k;
}

core::Trace trace_of(std::vector<core::KernelInvocation> calls, const std::string& storage) {
  core::Trace t;
  t.source_json = nlohmann::json{{"gpu", "NVIDIA H100 80GB HBM3"}, {"storage", storage}}.dump();
  t.invocations = std::move(calls);
  return t;
}

TEST(Validation, NativePathMatchesShapesAndWeightsByFp32Calls) {
  const uint64_t big = 64ull << 20;  // 256 MB at FP32: DRAM-bound, beyond any L2
  const core::Trace fp32 = trace_of({call("fk", core::Phase::kIk, big, 100, 10, core::Access::kWrite),
                                     call("coll", core::Phase::kIk, big, 100, 10, core::Access::kRead),
                                     call("only_fp32", core::Phase::kTrajopt, 1024, 5, 1, core::Access::kRead)},
                                    "fp32");
  // The narrow run: fk twice as fast, coll unchanged; it called them a different number of times.
  const core::Trace fp16 = trace_of({call("fk", core::Phase::kIk, big, 50, 3, core::Access::kWrite),
                                     call("coll", core::Phase::kIk, big, 100, 7, core::Access::kRead)},
                                    "fp16");
  const core::PrecisionConfig config = core::uniform_precision(core::kFp16, "fp16");
  const DeviceProfile h100 = find_device_profile("h100_sxm5_80gb");
  ModelOptions o;
  o.placement = Placement::kSmInstructions;
  const TrafficModel model(h100, h100, o);
  const PathComparison c = compare_native_path(fp32, fp16, config, model, "test");
  EXPECT_EQ(c.storage, "fp16");
  EXPECT_EQ(c.unmatched_shapes, 1u);
  ASSERT_EQ(c.shapes.size(), 2u);
  const ShapeComparison& fk = c.shapes[0].kernel == "fk" ? c.shapes[0] : c.shapes[1];
  EXPECT_DOUBLE_EQ(fk.measured_speedup(), 2.0);
  EXPECT_GT(fk.predicted_speedup(), 1.2);  // half the bytes of a DRAM-bound kernel
  // Weighted by the FP32 calls (10 each): (1000 + 1000) / (500 + 1000).
  const TimeTotals& ik = c.phases[static_cast<int>(core::Phase::kIk)];
  EXPECT_NEAR(ik.measured_speedup(), 2000.0 / 1500.0, 1e-12);
  EXPECT_NEAR(c.total.measured_speedup(), ik.measured_speedup(), 1e-12);
  EXPECT_NEAR(c.total.speedup_error_pp(), 100 * (c.total.predicted_speedup() - c.total.measured_speedup()), 1e-9);
  // The byte-ratio baseline over the matched tensor kernels: FP16 halves their bytes.
  EXPECT_NEAR(c.byte_ratio_speedup(), 2.0, 1e-12);
  EXPECT_NEAR(c.byte_ratio_error_pp(), 100 * (2.0 - c.tensor_kernels.measured_speedup()), 1e-9);
}

TEST(Validation, ProxyPredictsEveryWidthAndRejectsBadFiles) {
  const std::filesystem::path dir = std::filesystem::path(testing::TempDir()) / "vapr_proxy_validation";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const uint64_t n = 1ull << 26;
  core::Trace t = trace_of({call("proxy_produce", core::Phase::kOther, n, 90, 1, core::Access::kWrite),
                            call("proxy_consume", core::Phase::kOther, n, 90, 1, core::Access::kRead)},
                           "fp32");
  for (auto& k : t.invocations) {
    k.loop_id = 1;
    k.loop_count = 50;
  }
  std::ofstream(dir / "proxy_67108864_fp32.trace.json") << core::trace_to_json(t);
  nlohmann::json j = {{"schema", "vapr.traffic-proxy/1"}, {"gpu", "NVIDIA H100 80GB HBM3"}, {"alu_ops_per_value", 4}};
  for (int w : {32, 16, 8, 4})
    j["runs"].push_back({{"values", n}, {"width", w}, {"produce_us", 90.0 * w / 32}, {"consume_us", 90.0 * w / 32}});
  std::ofstream(dir / "proxy_measured.json") << j.dump();
  const ProxyValidation v = compare_proxy(dir, ModelOptions{});
  EXPECT_EQ(v.device, "h100_sxm5_80gb");
  EXPECT_DOUBLE_EQ(v.instructions_per_value, proxy_instructions_per_value(4));
  ASSERT_EQ(v.runs.size(), 3u);
  for (const ProxyComparison& c : v.runs) {
    EXPECT_DOUBLE_EQ(c.measured_speedup(), 32.0 / c.width);
    EXPECT_GT(c.predicted_speedup(), 1.0);
  }
  EXPECT_LT(v.runs[0].predicted_speedup(), v.runs[2].predicted_speedup());  // 16 bits < 4 bits
  std::ofstream(dir / "proxy_measured.json") << R"({"schema": "other"})";
  try {
    compare_proxy(dir, ModelOptions{});
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("proxy_measured.json"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vapr::gpu_model
