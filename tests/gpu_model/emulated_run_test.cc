// Estimates from emulated runs: a configuration's sequence is priced with the FP32 run's
// per-call times (exact where the work matches, interpolated in size where it does not), and
// a configuration that makes the planner do twice the work is slower, whatever its bytes say.
#include "vapr/gpu_model/emulated_run.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <optional>

#include "vapr/core/error.h"
#include "vapr/core/format_name.h"

namespace vapr::gpu_model {
namespace {

using core::Access;
using core::Tensor;

core::KernelInvocation call(const char* name, core::Phase phase, double time_us, uint64_t values, uint32_t repeat = 1) {
  core::KernelInvocation k;
  k.kernel = name;
  k.phase = phase;
  k.time_us = time_us;
  k.repeat = repeat;
  k.tensors.push_back({Tensor::kOutSpheres, Access::kWrite, values, values * 4, 1.0});
  return k;
}

core::Trace fp32_gpu_trace() {
  core::Trace t;
  t.source_json = R"({"storage": "fp32", "env": "e", "seeds": "default", "problems": "1", "backend": "cuda",
                      "gpu": "NVIDIA H100 80GB HBM3"})";
  t.invocations.push_back(call("forward_kinematics", core::Phase::kIk, 10.0, 1000, 4));
  t.invocations.push_back(call("forward_kinematics", core::Phase::kIk, 30.0, 3000));
  t.invocations.push_back(call("world_collision", core::Phase::kTrajopt, 50.0, 64000, 2));
  return t;
}

TEST(EmulatedRun, SequencesArePricedExactlyOrBySize) {
  core::Trace sequence;
  sequence.source_json = R"({"storage": "fake-x"})";
  sequence.invocations.push_back(call("forward_kinematics", core::Phase::kIk, 999.0, 1000, 3));  // exact
  sequence.invocations.push_back(call("forward_kinematics", core::Phase::kIk, 999.0, 2000));  // between 1000 and 3000
  sequence.invocations.push_back(call("forward_kinematics", core::Phase::kIk, 999.0, 500));   // below: the smallest
  sequence.invocations.push_back(call("forward_kinematics", core::Phase::kIk, 999.0, 6000));  // above: in proportion
  sequence.invocations.push_back(call("world_collision", core::Phase::kGeometric, 999.0, 64000));  // other phase
  const PricedSequence p = price_sequence(fp32_gpu_trace(), sequence);
  ASSERT_EQ(p.trace.invocations.size(), 5u);
  EXPECT_DOUBLE_EQ(p.trace.invocations[0].time_us, 10.0);
  EXPECT_DOUBLE_EQ(p.trace.invocations[1].time_us, 20.0);
  EXPECT_DOUBLE_EQ(p.trace.invocations[2].time_us, 10.0);
  EXPECT_DOUBLE_EQ(p.trace.invocations[3].time_us, 60.0);
  EXPECT_DOUBLE_EQ(p.trace.invocations[4].time_us, 50.0);
  EXPECT_EQ(p.calls, 7u);
  EXPECT_EQ(p.exact_calls, 3u);
  EXPECT_EQ(p.interpolated_calls, 4u);
  EXPECT_EQ(p.trace.source_field("storage"), "fp32");
  EXPECT_EQ(p.trace.source_field("priced_from"), "fake-x");

  core::Trace unknown;
  unknown.invocations.push_back(call("smoothness", core::Phase::kTrajopt, 1.0, 10));
  EXPECT_THROW(price_sequence(fp32_gpu_trace(), unknown), TraceError);
}

core::KernelInvocation direction(double time_us, std::optional<double> pairs, uint32_t repeat = 1) {
  core::KernelInvocation k;
  k.kernel = "lbfgs_direction";
  k.phase = core::Phase::kTrajopt;
  k.time_us = time_us;
  k.repeat = repeat;
  k.other_read_bytes = 4096;
  k.lbfgs_pairs = pairs;
  return k;
}

// The FP8 gain measured on the GPU sits in lbfgs_direction: the same calls, cheaper because
// fewer curvature pairs survive. A sequence that records its pairs is priced by them.
TEST(EmulatedRun, DirectionCallsArePricedByThePairsTheyHeld) {
  core::Trace fp32 = fp32_gpu_trace();
  fp32.invocations.push_back(direction(10.0, 0.0, 2));  // time = 10 + 5 * pairs over pairs 0..4
  fp32.invocations.push_back(direction(20.0, 2.0, 2));
  fp32.invocations.push_back(direction(30.0, 4.0, 2));
  core::Trace sequence;
  sequence.source_json = R"({"storage": "fake-x"})";
  sequence.invocations.push_back(direction(999.0, 1.0, 3));        // on the line
  sequence.invocations.push_back(direction(999.0, 7.0));           // past the measured range: clamped to 4
  sequence.invocations.push_back(direction(999.0, std::nullopt));  // no pairs: the mean per call
  const PricedSequence p = price_sequence(fp32, sequence);
  EXPECT_NEAR(p.trace.invocations[0].time_us, 15.0, 1e-9);
  EXPECT_NEAR(p.trace.invocations[1].time_us, 30.0, 1e-9);
  EXPECT_NEAR(p.trace.invocations[2].time_us, 20.0, 1e-9);
  EXPECT_EQ(p.pairs_priced_calls, 4u);
  EXPECT_EQ(p.exact_calls, 5u);

  // One pair count measured: no line to read, the mean per call.
  core::Trace flat = fp32_gpu_trace();
  flat.invocations.push_back(direction(12.0, 3.0, 5));
  const PricedSequence q = price_sequence(flat, sequence);
  EXPECT_NEAR(q.trace.invocations[0].time_us, 12.0, 1e-9);
  EXPECT_EQ(q.pairs_priced_calls, 0u);
}

void write(const std::filesystem::path& path, const core::Trace& t) { std::ofstream(path) << core::trace_to_json(t); }

TEST(EmulatedRun, ExtraWorkIsPricedAndUnpairedRunsAreNamed) {
  const auto dir = std::filesystem::temp_directory_path() / "vapr_emulated_run_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  write(dir / "e_default_fp32.trace.json", fp32_gpu_trace());
  core::Trace twice = fp32_gpu_trace();
  for (core::KernelInvocation& k : twice.invocations) k.repeat *= 2;  // every call twice: more attempts
  twice.source_json = R"({"storage": "fake-narrow", "env": "e", "seeds": "default", "problems": "1", "backend": "cuda",
                          "gpu": "NVIDIA H100 80GB HBM3"})";
  core::PrecisionConfig narrow;
  narrow.name = "narrow";
  narrow.format(Tensor::kOutSpheres) = core::parse_format("e2m1fn");
  twice.precision_json = core::precision_config_to_json(narrow);
  write(dir / "e_default_fake-narrow.trace.json", twice);

  EmulatedInputs in;
  in.runs = load_emulated_runs(dir);
  ASSERT_EQ(in.runs.size(), 2u);
  in.devices = {find_device_profile("h100_sxm5_80gb")};
  const ConverterTiming timing = load_converter_timing(std::filesystem::path(VAPR_SOURCE_DIR) / "reports" / "sim" /
                                                       "converter_timing_catalog_h100_sxm5_80gb.json");
  in.timing = &timing;
  const std::vector<EmulatedEstimate> e = estimate_emulated(in);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].config_calls, 2 * e[0].fp32_calls);
  EXPECT_NEAR(e[0].work_ratio, 2.0, 1e-9);
  EXPECT_LT(e[0].speedup, 0.6);                             // twice the work costs more than 4x fewer bytes save here
  EXPECT_NEAR(e[0].bytes_only_speedup, 1.0, 0.01);          // the old estimate: tensors in L2, nothing changes
  EXPECT_DOUBLE_EQ(e[0].tensor_kernel_call_ratio[0], 2.0);  // world_collision
  EXPECT_EQ(e[0].measured_speedup, 0.0);                    // fake-quant: the GPU's times are not the configuration's
  EXPECT_NE(emulated_markdown(e, "vapr simulate --emulated d", dir).find("| e/default | narrow (lsu) |"),
            std::string::npos);

  std::filesystem::remove(dir / "e_default_fp32.trace.json");
  in.runs = load_emulated_runs(dir);
  try {
    estimate_emulated(in);
    FAIL() << "an unpaired run must be an error";
  } catch (const TraceError& error) {
    EXPECT_NE(std::string(error.what()).find("no FP32 run of the same problems and seeds"), std::string::npos);
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vapr::gpu_model
