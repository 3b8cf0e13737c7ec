// The SM-scaling fit on MPS slices: synthetic slices whose times follow a known issue demand
// give that demand back from the training SM counts alone, and the held-out points are
// predicted from it; traces without their SM count are refused by name.
#include "vapr/gpu_model/sm_scaling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "vapr/core/error.h"

namespace vapr::gpu_model {
namespace {

namespace fs = std::filesystem;

// A kernel of 200 blocks (each on its own SM up to 200 SMs) and one of 8 blocks, their times at s
// SMs following the model with issue demands 0.5 and 0.9: t(s) = t132 max(1, u min(G,132) / min(G,s)).
core::Trace slice_trace(int sms, const std::string& env) {
  core::Trace t;
  t.source_json = fmt::format(R"({{"storage": "fp32", "env": "{}", "seeds": "default", "sms": "{}"}})", env, sms);
  auto add = [&](const char* kernel, uint32_t blocks, double u, double t_whole) {
    core::KernelInvocation k;
    k.kernel = kernel;
    k.phase = core::Phase::kIk;
    k.grid = {blocks, 1, 1};
    k.block = {128, 1, 1};
    k.repeat = 10;
    const double occupied_whole = std::min<double>(blocks, 132), occupied = std::min<double>(blocks, sms);
    k.time_us = 2.0 + t_whole * std::max(1.0, u * occupied_whole / occupied);  // 2 us: the model's launch time
    t.invocations.push_back(k);
  };
  add("wide", 200, 0.5, 40.0);
  add("narrow", 8, 0.9, 10.0);
  return t;
}

TEST(SmScaling, FitRecoversTheIssueDemandAndPredictsHeldOutSlices) {
  const fs::path dir = fs::temp_directory_path() / "vapr_sm_scaling_test";
  fs::remove_all(dir);
  for (int sms : {132, 66, 32, 14, 8})
    for (const std::string env : {"a", "b"})
      for (int trial : {1, 2}) {
        const fs::path d = dir / fmt::format("mps{}", sms) / fmt::format("trial{}", trial);
        fs::create_directories(d);
        std::ofstream(d / (env + "_default_fp32.trace.json")) << core::trace_to_json(slice_trace(sms, env));
      }
  const std::vector<SliceRun> runs = load_slice_runs(dir);
  ASSERT_EQ(runs.size(), 20u);
  SliceSplit split;
  split.test_sms = {66, 14};
  split.test_envs = {"b"};
  const ConverterTiming timing = load_converter_timing(fs::path(VAPR_SOURCE_DIR) / "reports" / "sim" /
                                                       "converter_timing_catalog_h100_sxm5_80gb.json");
  const SliceValidation v = validate_slices(runs, find_device_profile("h100_sxm5_80gb"), split, {}, timing);
  EXPECT_NEAR(v.fit.issue_demand.at("wide"), 0.5, 0.011);
  // 8 blocks never lack SMs at the training counts (32, 8): the demand cannot show, and the fit
  // keeps the largest, which predicts the most slowdown.
  EXPECT_EQ(v.fit.issue_demand.at("narrow"), 1.0);
  EXPECT_EQ(v.fit.training_points.at("wide"), 2);  // env a at 32 and 8 SMs
  int test = 0;
  for (const SlicePoint& p : v.points) {
    if (!p.test) continue;
    ++test;
    EXPECT_NEAR(p.predicted_fp32_us, p.measured_fp32_us, 0.02 * p.measured_fp32_us) << p.kernel << " " << p.sms;
  }
  EXPECT_EQ(test, 2 * (2 + 4));  // kernels x (env a at 66, 14 + env b at 66, 32, 14, 8)
  EXPECT_NE(slice_report_markdown(v, "test").find("| model | 12 | 12 |"), std::string::npos);

  const fs::path fit = dir / "fit.json";
  std::ofstream(fit) << slice_fit_json(v, "test");
  EXPECT_EQ(read_issue_demand(fit), v.fit.issue_demand);

  std::ofstream(dir / "mps8" / "trial1" / "old_default_fp32.trace.json")
      << R"({"schema": "vapr.trace/1", "source": {"storage": "fp32", "env": "old", "seeds": "default"}, "invocations": []})";
  try {
    load_slice_runs(dir);
    FAIL() << "a trace without its SM count must be refused";
  } catch (const TraceError& e) {
    EXPECT_NE(std::string(e.what()).find("old_default_fp32.trace.json: /source/sms ''"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vapr::gpu_model
