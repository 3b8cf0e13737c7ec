// The fixed time per call: recovered from traces whose times are a known line in the bytes,
// refused where the data cannot tell it, clamped to the fastest call, read back with clear
// errors; and in the traffic model, a fixed part that the format does not move and that scales
// with the clock.
#include "vapr/gpu_model/launch_fit.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/gpu_model/traffic_model.h"

namespace vapr::gpu_model {
namespace {

using core::Access;
using core::Tensor;

// One record of `kernel` moving `values` FP32 values of out_spheres, taking `us` per call.
core::KernelInvocation call(const char* kernel, uint64_t values, double us, uint32_t repeat = 4) {
  core::KernelInvocation k;
  k.kernel = kernel;
  k.phase = core::Phase::kIk;
  k.time_us = us;
  k.repeat = repeat;
  k.tensors = {{Tensor::kOutSpheres, Access::kWrite, values, values * 4, 1.0}};
  return k;
}

SimulationTrace trace(std::vector<core::KernelInvocation> records, const char* file) {
  SimulationTrace t;
  t.file = file;
  t.measured_on = find_device_profile("h100_sxm5_80gb");
  t.trace.source_json = R"({"storage": "fp32"})";
  t.trace.invocations = std::move(records);
  return t;
}

// t = 5 us + 1 us per MB.
double line(uint64_t values) { return 5.0 + 1e-6 * static_cast<double>(values * 4); }

TEST(LaunchFit, RecoversTheFixedTimeAndRefusesWhatTheDataCannotTell) {
  const std::vector<SimulationTrace> traces = {trace({call("fk", 1000, line(1000)), call("fk", 100000, line(100000)),
                                                      call("one_size", 1000, 9.0), call("fast_small", 1000, 2.0)},
                                                     "a"),
                                               trace({call("fk", 1000000, line(1000000)), call("one_size", 1000, 9.5),
                                                      call("fast_small", 1000000, 30.0), call("alone", 1000, 3.0)},
                                                     "b")};
  const LaunchFit fit = fit_launch_costs(traces, 2.0);
  std::map<std::string, KernelLaunchFit> by;
  for (const KernelLaunchFit& k : fit.kernels) by[k.kernel] = k;
  ASSERT_TRUE(by.at("fk").used);
  EXPECT_NEAR(by.at("fk").fixed_us, 5.0, 1e-6);
  EXPECT_NEAR(by.at("fk").us_per_mb, 1.0, 1e-6);
  EXPECT_NEAR(by.at("fk").r2, 1.0, 1e-9);
  EXPECT_EQ(by.at("fk").traces, 2u);
  EXPECT_FALSE(by.at("one_size").used);  // no spread in bytes
  EXPECT_NE(by.at("one_size").why.find("span"), std::string::npos);
  EXPECT_FALSE(by.at("alone").used);  // one trace
  // The line through (4 kB, 2 us) and (4 MB, 30 us) meets the axis near 2 us, so the intercept
  // stays; were it above the fastest call it would be clamped to it.
  EXPECT_TRUE(by.at("fast_small").used);
  EXPECT_LE(by.at("fast_small").fixed_us, 2.0 + 1e-9);
  EXPECT_EQ(fit.launch_us().size(), 2u);
  EXPECT_THROW(fit_launch_costs({}, 2.0), ConfigError);

  // A convex kernel: fast small calls, a line that overshoots them.
  const LaunchFit convex = fit_launch_costs(
      {trace({call("c", 1000, 1.0), call("c", 500000, 20.0)}, "a"), trace({call("c", 1000000, 21.0)}, "b")}, 2.0);
  ASSERT_TRUE(convex.kernels[0].used);
  EXPECT_TRUE(convex.kernels[0].clamped);
  EXPECT_DOUBLE_EQ(convex.kernels[0].fixed_us, 1.0);
  EXPECT_GT(convex.kernels[0].intercept_us, 1.0);
}

TEST(LaunchFit, FitFilesRoundTripAndBadOnesAreNamed) {
  const LaunchFit fit = fit_launch_costs({trace({call("fk", 1000, line(1000)), call("fk", 100000, line(100000))}, "a"),
                                          trace({call("fk", 1000000, line(1000000))}, "b")},
                                         2.0);
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / ("vapr_launch_fit_" + std::to_string(::getpid()) + ".json");
  std::ofstream(file) << launch_fit_json(fit, "test");
  const std::map<std::string, double> read = read_launch_fit(file);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_NEAR(read.at("fk"), 5.0, 1e-6);
  EXPECT_NE(launch_fit_markdown(fit, "test").find("| fk | yes | 5.00 |"), std::string::npos);
  std::ofstream(file) << R"({"schema": "vapr.launch-fit/1", "kernels": {"fk": {"used": true, "fixed_us": -1}}})";
  try {
    read_launch_fit(file);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/kernels/fk/fixed_us must be a finite number >= 0"), std::string::npos)
        << e.what();
  }
  std::ofstream(file) << R"({"schema": "vapr.sm-scaling/1"})";
  EXPECT_THROW(read_launch_fit(file), ConfigError);
  std::filesystem::remove(file);
}

// Two calls moving 40 MB each: with a fitted fixed time of 20 us a call, the narrow format
// cannot take a call below it (the bytes move only the rest), the calibration still reproduces
// the trace, and on another device the fixed part scales with the clock.
TEST(LaunchFit, TheModelKeepsTheFixedPartOutOfTheBytes) {
  const uint64_t n = 10'000'000;
  core::Trace t;
  t.source_json = R"({"storage": "fp32"})";
  t.invocations = {call("fk", n, 30.0, 1), call("fk", n, 30.0, 1)};
  t.invocations[1].tensors[0].access = Access::kRead;
  core::PrecisionConfig e4m3;
  e4m3.format(Tensor::kOutSpheres) = core::parse_format("e4m3fn");
  const DeviceProfile h100 = find_device_profile("h100_sxm5_80gb");
  ModelOptions plain, fitted;
  fitted.fixed_us_by_kernel = {{"fk", 20.0}};
  const Prediction a = TrafficModel(h100, h100, plain).predict(t, e4m3);
  const Prediction b = TrafficModel(h100, h100, fitted).predict(t, e4m3);
  EXPECT_NEAR(b.total_fp32_us(), 60.0, 1e-9);  // still reproduces the trace
  EXPECT_GT(a.speedup(), 1.0);
  EXPECT_GT(b.speedup(), 1.0);
  for (const KernelPrediction& k : b.kernels) EXPECT_GE(k.predicted_us, 20.0 - 1e-9);
  // The fixed part is no longer counted as compute, so what is left of a call is memory-bound
  // and the narrow format's share of the gain is larger: the split, not a constant, decides.
  EXPECT_NE(a.speedup(), b.speedup());
  // On a slower clock the fixed 18 us (20 minus the 2 us launch) of each call take longer.
  DeviceProfile slow = h100;
  slow.sm_clock_mhz.value = h100.sm_clock_mhz.value / 2;
  const Prediction c = TrafficModel(h100, slow, fitted).predict(t, core::PrecisionConfig{});
  EXPECT_GE(c.kernels[0].fp32_us, 2.0 + 2 * 18.0);
  ModelOptions bad;
  bad.fixed_us_by_kernel = {{"fk", -1.0}};
  EXPECT_THROW(TrafficModel(h100, h100, bad), ConfigError);
}

}  // namespace
}  // namespace vapr::gpu_model
