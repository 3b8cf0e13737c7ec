// The traffic model: calibration reproduces the FP32 trace, and the prediction moves the way
// the physics says when the format, L2 size, bandwidth or converter timing moves.
#include "vapr/gpu_model/traffic_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "vapr/core/error.h"
#include "vapr/core/format_name.h"

namespace vapr::gpu_model {
namespace {

using core::Access;
using core::Tensor;

core::KernelInvocation kernel(const char* name, double time_us, std::vector<core::TensorAccess> tensors,
                              uint32_t loop_count = 1) {
  core::KernelInvocation k;
  k.kernel = name;
  k.phase = core::Phase::kIk;
  k.time_us = time_us;
  k.tensors = std::move(tensors);
  if (loop_count > 1) {
    k.loop_id = 1;
    k.loop_count = loop_count;
  }
  return k;
}

core::TensorAccess fp32(Tensor t, Access a, uint64_t values) { return {t, a, values, values * 4, 1.0}; }

// FK writes out_spheres (40 MB), collision reads it and writes closest_pt (40 MB), a
// memory-bound pair (at 3.03 TB/s 40 MB take 13.2 us); then a compute-bound kernel that
// touches little.
core::Trace trace() {
  const uint64_t n = 10'000'000;
  core::Trace t;
  t.source_json = R"({"storage": "fp32"})";
  t.invocations.push_back(kernel("fk", 15.0, {fp32(Tensor::kOutSpheres, Access::kWrite, n)}, 10));
  t.invocations.push_back(
      kernel("collision", 28.0,
             {fp32(Tensor::kOutSpheres, Access::kRead, n), fp32(Tensor::kClosestPt, Access::kWrite, n)}, 10));
  t.invocations.push_back(kernel("compute_heavy", 50.0, {fp32(Tensor::kOutVec, Access::kWrite, 1000)}, 10));
  return t;
}

DeviceProfile h100() { return find_device_profile("h100_sxm5_80gb"); }

core::PrecisionConfig config(const char* out_spheres, const char* closest_pt) {
  core::PrecisionConfig c;
  c.name = "test";
  c.format(Tensor::kOutSpheres) = core::parse_format(out_spheres);
  c.format(Tensor::kClosestPt) = core::parse_format(closest_pt);
  return c;
}

TEST(TrafficModel, Fp32OnTheTraceDeviceReproducesTheTrace) {
  const TrafficModel model(h100(), h100(), ModelOptions{});
  const Prediction p = model.predict(trace(), core::PrecisionConfig{});
  ASSERT_EQ(p.kernels.size(), 3u);
  for (const KernelPrediction& k : p.kernels) {
    EXPECT_NEAR(k.fp32_us, k.measured_us, 1e-9 * k.measured_us) << k.kernel;
    EXPECT_NEAR(k.predicted_us, k.measured_us, 1e-9 * k.measured_us) << k.kernel;
    EXPECT_EQ(k.invocations, 10u);
  }
  EXPECT_NEAR(p.speedup(), 1.0, 1e-12);
}

TEST(TrafficModel, NarrowFormatsSpeedUpMemoryBoundKernelsOnly) {
  const TrafficModel model(h100(), h100(), ModelOptions{});
  const Prediction p = model.predict(trace(), config("fp16", "e4m3fn"));
  EXPECT_LT(p.kernels[0].predicted_us, p.kernels[0].fp32_us);
  EXPECT_LT(p.kernels[1].predicted_us, p.kernels[1].fp32_us);
  EXPECT_NEAR(p.kernels[2].predicted_us, p.kernels[2].fp32_us, 1e-9);  // touches no narrowed tensor
  EXPECT_GT(p.speedup(), 1.0);
  EXPECT_EQ(p.kernels[1].tensor_bytes, 10.0 * (20e6 + 10e6));  // fp16 read + e4m3 write
  // On the H100 both narrowed tensors (20 + 10 MB) then fit L2 and DRAM drops out, so going
  // narrower gains nothing more; with a 4 MiB L2 they stream, and narrower is faster still.
  EXPECT_DOUBLE_EQ(p.kernels[1].dram_bytes, 0.0);
  EXPECT_DOUBLE_EQ(model.predict(trace(), config("e4m3fn", "e2m1fn")).speedup(), p.speedup());
  DeviceProfile small = h100();
  small.l2_size_mib.value = 4;
  const TrafficModel on_small(h100(), small, ModelOptions{});
  EXPECT_GT(on_small.predict(trace(), config("e4m3fn", "e2m1fn")).speedup(),
            on_small.predict(trace(), config("fp16", "e4m3fn")).speedup());
}

TEST(TrafficModel, BlockFormatsPayForTheirScales) {
  // With a 4 MiB L2 the tensors stream, so the bytes decide: MXFP8 moves 8.25 bits a value,
  // plain E4M3 8 (the same element, the same converter timing), MXFP4 4.25.
  DeviceProfile small = h100();
  small.l2_size_mib.value = 4;
  const TrafficModel model(h100(), small, ModelOptions{});
  core::PrecisionConfig mx = config("e4m3fn", "e4m3fn");
  mx.blocks[static_cast<int>(Tensor::kOutSpheres)] = core::kMxfp8E4M3;
  mx.blocks[static_cast<int>(Tensor::kClosestPt)] = core::kMxfp8E4M3;
  const Prediction plain = model.predict(trace(), config("e4m3fn", "e4m3fn"));
  const Prediction block = model.predict(trace(), mx);
  const double n = 10'000'000;
  EXPECT_DOUBLE_EQ(plain.kernels[1].tensor_bytes, 10.0 * (n + n));
  EXPECT_DOUBLE_EQ(block.kernels[1].tensor_bytes, 10.0 * 2 * (n + n / 32));
  EXPECT_GT(block.kernels[1].predicted_us, plain.kernels[1].predicted_us);
  EXPECT_LT(block.kernels[1].predicted_us, block.kernels[1].fp32_us);
  core::PrecisionConfig mx4 = mx;
  mx4.format(Tensor::kOutSpheres) = mx4.format(Tensor::kClosestPt) = core::kE2M1Fn;
  mx4.blocks[static_cast<int>(Tensor::kOutSpheres)] = mx4.blocks[static_cast<int>(Tensor::kClosestPt)] = core::kMxfp4;
  EXPECT_GT(model.predict(trace(), mx4).speedup(), block.speedup());
}

TEST(TrafficModel, L2SizeMovesThePrediction) {
  // With out_spheres (40 MB at FP32) resident in a big L2 the collision kernel reads it from
  // L2; with a small L2 it comes from DRAM.
  DeviceProfile small = h100();
  small.l2_size_mib.value = 8;
  DeviceProfile big = h100();
  big.l2_size_mib.value = 512;
  const ModelOptions o;
  const Prediction in_small = TrafficModel(h100(), small, o).predict(trace(), core::PrecisionConfig{});
  const Prediction in_big = TrafficModel(h100(), big, o).predict(trace(), core::PrecisionConfig{});
  EXPECT_GT(in_small.kernels[1].dram_bytes_fp32, in_big.kernels[1].dram_bytes_fp32);
  EXPECT_GT(in_small.total_fp32_us(), in_big.total_fp32_us());
  // A format that makes the tensor fit L2 removes its DRAM read: collision then moves only
  // closest_pt's 40 MB write, half its FP32 traffic, and FK's write stays in L2.
  DeviceProfile mid = h100();
  mid.l2_size_mib.value = 40;  // 30 MiB usable: 40 MB FP32 streams, 10 MB E4M3 fits
  const Prediction narrow = TrafficModel(h100(), mid, o).predict(trace(), config("e4m3fn", "fp32"));
  EXPECT_DOUBLE_EQ(narrow.kernels[1].dram_bytes_fp32, 10 * 80e6);
  EXPECT_DOUBLE_EQ(narrow.kernels[1].dram_bytes, 10 * 40e6);
  EXPECT_DOUBLE_EQ(narrow.kernels[0].dram_bytes, 0.0);
}

TEST(TrafficModel, BandwidthMovesThePrediction) {
  DeviceProfile slow = h100();
  slow.dram_bandwidth_gbps.value /= 4;
  slow.measured_copy_bandwidth_gbps.reset();
  ModelOptions o;
  o.measured_bandwidth = false;
  const Prediction base = TrafficModel(h100(), h100(), o).predict(trace(), config("fp16", "fp16"));
  const Prediction on_slow = TrafficModel(h100(), slow, o).predict(trace(), config("fp16", "fp16"));
  EXPECT_GT(on_slow.total_fp32_us(), base.total_fp32_us());
  EXPECT_GT(on_slow.speedup(), base.speedup());  // memory matters more where bandwidth is scarce
}

TEST(TrafficModel, ConverterTimingMovesThePrediction) {
  ModelOptions fast, slow;
  slow.converter.values_per_cycle_per_sm = 0.5;  // far below the memory rate
  slow.converter.latency_cycles = 50;
  const Prediction a = TrafficModel(h100(), h100(), fast).predict(trace(), config("e4m3fn", "e4m3fn"));
  const Prediction b = TrafficModel(h100(), h100(), slow).predict(trace(), config("e4m3fn", "e4m3fn"));
  EXPECT_GT(b.total_us(), a.total_us());
  EXPECT_GT(b.kernels[0].convert_us, 0.0);
  ModelOptions in_sm;
  in_sm.placement = Placement::kSmInstructions;
  in_sm.converter.sm_issue_slots_per_value = 50;
  const Prediction c = TrafficModel(h100(), h100(), in_sm).predict(trace(), config("e4m3fn", "e4m3fn"));
  EXPECT_GT(c.total_us(), a.total_us());
}

TEST(TrafficModel, OtherDevicesScaleComputeAndMemory) {
  const Prediction orin = TrafficModel(h100(), find_device_profile("jetson_agx_orin_15w"), ModelOptions{})
                              .predict(trace(), config("fp16", "e4m3fn"));
  EXPECT_GT(orin.total_fp32_us(), 20 * trace().invocations.size());  // far slower than the H100
  EXPECT_GT(orin.speedup(), 1.0);
}

// A launch of 4224 blocks of 256 threads: 8 resident a SM, 4 waves on 132 SMs, 16 on 33.
core::KernelInvocation launch_shaped(uint32_t blocks, double time_us) {
  core::KernelInvocation k = kernel("latency_bound", time_us, {fp32(Tensor::kOutVec, Access::kWrite, 1000)});
  k.grid = {blocks, 1, 1};
  k.block = {256, 1, 1};
  return k;
}

TEST(TrafficModel, LatencyBoundKernelsScaleWithTheirWaves) {
  core::Trace t;
  t.source_json = R"({"storage": "fp32"})";
  t.invocations = {launch_shaped(4224, 102.0), launch_shaped(125, 102.0)};
  DeviceProfile quarter = h100();
  quarter.sms.value = 33;
  ModelOptions o;
  o.default_issue_demand = 0;  // latency-bound: no issue capacity to run out of
  const Prediction p = TrafficModel(h100(), quarter, o).predict(t, core::PrecisionConfig{});
  const double launch = o.launch_us;
  EXPECT_NEAR((p.kernels[0].fp32_us - launch) / (102.0 - launch), 4.0, 1e-3);  // 16 waves for 4
  EXPECT_NEAR((p.kernels[1].fp32_us - launch) / (102.0 - launch), 1.0, 1e-3);  // one wave either way
  // A throughput-bound kernel (u = 1) follows the occupied SMs instead: 125 blocks on 33 SMs.
  o.default_issue_demand = 1;
  const Prediction q = TrafficModel(h100(), quarter, o).predict(t, core::PrecisionConfig{});
  EXPECT_NEAR((q.kernels[1].fp32_us - launch) / (102.0 - launch), 125.0 / 33.0, 1e-3);
}

// A producer writes 1M values and a consumer reads them back: both stay in L2, so the DRAM
// term sees no change, and only the L2 (and LSU) terms price the narrower format.
core::Trace l2_resident_pair(double time_us) {
  const uint64_t n = 1 << 20;
  core::Trace t;
  t.source_json = R"({"storage": "fp32"})";
  t.invocations.push_back(kernel("producer", time_us, {fp32(Tensor::kOutSpheres, Access::kWrite, n)}));
  t.invocations.push_back(kernel("consumer", time_us, {fp32(Tensor::kOutSpheres, Access::kRead, n)}));
  return t;
}

TEST(TrafficModel, L2AndLsuTermsPriceTensorsThatStayInL2) {
  // 4 MiB through L2 at 64 B per SM cycle on 132 SMs at 1980 MHz take 0.25 us: an L2-bound
  // kernel of 0.25 us beyond its launch.
  const core::Trace t = l2_resident_pair(2.0 + 0.26);
  core::PrecisionConfig e4m3;
  e4m3.format(Tensor::kOutSpheres) = core::parse_format("e4m3fn");
  auto consumer_speedup = [&](MemoryTerms terms, Placement placement) {
    ModelOptions o;
    o.memory_terms = terms;
    o.placement = placement;
    o.converter.latency_cycles = 0;
    o.converter.sm_issue_slots_per_value = 0;
    const KernelPrediction k = TrafficModel(h100(), h100(), o).predict(t, e4m3).kernels[1];
    EXPECT_DOUBLE_EQ(k.dram_bytes, 0.0);
    EXPECT_DOUBLE_EQ(k.l2_bytes, k.l2_bytes_fp32 / 4);
    return k.fp32_us / k.predicted_us;
  };
  EXPECT_NEAR(consumer_speedup({false, false}, Placement::kSmInstructions), 1.0, 1e-9);
  const double l2 = consumer_speedup({true, false}, Placement::kSmInstructions);
  EXPECT_GT(l2, 1.05);
  // SM placement loads packed words (4 values an access), so the LSU term does not bind ...
  EXPECT_NEAR(consumer_speedup({true, true}, Placement::kSmInstructions), l2, 1e-9);
  // ... but the LSU unit hands one FP32 value an access: 1M accesses at 32 a cycle cap the gain.
  const double lsu = consumer_speedup({true, true}, Placement::kLoadStoreUnit);
  EXPECT_GT(lsu, 1.0);
  EXPECT_LT(lsu, l2 - 0.01);
}

TEST(TrafficModel, MemoryTermsHaveNames) {
  for (const bool l2 : {false, true})
    for (const bool lsu : {false, true}) {
      const MemoryTerms terms = parse_memory_terms(memory_terms_name({l2, lsu}), "--memory-terms");
      EXPECT_EQ(terms.l2, l2);
      EXPECT_EQ(terms.lsu, lsu);
    }
  EXPECT_EQ(memory_terms_name({}), "dram+l2+lsu");
  try {
    parse_memory_terms("l2", "--memory-terms");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--memory-terms l2: expected dram"), std::string::npos) << e.what();
  }
}

TEST(TrafficModel, RejectsWhatItCannotCalibrate) {
  core::Trace fp16 = trace();
  fp16.source_json = R"({"storage": "fp16"})";
  const TrafficModel model(h100(), h100(), ModelOptions{});
  EXPECT_THROW(model.predict(fp16, core::PrecisionConfig{}), TraceError);
  core::Trace narrow = trace();
  narrow.invocations[0].tensors[0].bytes /= 2;
  try {
    model.predict(narrow, core::PrecisionConfig{});
    FAIL();
  } catch (const TraceError& e) {
    EXPECT_NE(std::string(e.what()).find("/invocations/0: tensor 'out_spheres'"), std::string::npos) << e.what();
  }
  ModelOptions bad;
  bad.overlap = 1.5;
  EXPECT_THROW(TrafficModel(h100(), h100(), bad), ConfigError);
  bad = ModelOptions{};
  bad.converter.values_per_cycle_per_sm = std::nan("");
  EXPECT_THROW(TrafficModel(h100(), h100(), bad), ConfigError);
}

}  // namespace
}  // namespace vapr::gpu_model
