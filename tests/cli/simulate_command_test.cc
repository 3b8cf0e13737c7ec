// `vapr simulate` as a user runs it, on small synthetic FP32 traces written here: the files it
// writes parse, the speedup moves with the precision configuration, a missing gnuplot only
// skips the PNGs, and bad inputs give one clear line and a non-zero exit.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "vapr/core/trace.h"

#include "tests/support/run_command.h"

namespace {

namespace fs = std::filesystem;
using vapr::core::Access;
using vapr::core::Phase;
using vapr::core::Tensor;

using vapr::test::CommandResult;

CommandResult run(const std::string& args, const std::string& env = "") {
  return vapr::test::run_command(env + " " + std::string(VAPR_BINARY) + " " + args + " 2>&1");
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// One folder per process: CTest runs each test as its own process, several at a time.
const fs::path kTmp = fs::path(::testing::TempDir()) / ("simulate_cli_" + std::to_string(::getpid()));
const std::string kRepo = VAPR_SOURCE_DIR;

// The source fields of the planner's captures (seed counts as strings, as JSON allows either).
std::string fmt_source(const std::string& env, const std::string& seeds, int ik_seeds, int to_seeds) {
  return nlohmann::json{{"gpu", "NVIDIA H100 80GB HBM3"},
                        {"env", env},
                        {"seeds", seeds},
                        {"ik_seeds", std::to_string(ik_seeds)},
                        {"to_seeds", std::to_string(to_seeds)},
                        {"storage", "fp32"}}
      .dump();
}

// A memory-bound FP32 trace laid out as the planner's capture writes it: IK over [B,S,4] and
// trajectory optimisation over [B,H,S,4], B = seeds x 4 line-search points, H = 32, S = 59.
std::string write_trace(const std::string& env, const std::string& seeds, int ik_seeds, int to_seeds) {
  auto access = [](Tensor t, Access a, uint64_t n) { return vapr::core::TensorAccess{t, a, n, 4 * n, 1.0}; };
  auto kernel = [](const char* name, Phase phase, double us, std::vector<vapr::core::TensorAccess> tensors) {
    vapr::core::KernelInvocation k;
    k.kernel = name;
    k.phase = phase;
    k.time_us = us;
    k.repeat = 3;
    k.tensors = std::move(tensors);
    return k;
  };
  const uint64_t ik = uint64_t(ik_seeds) * 4 * 59 * 4, to = uint64_t(to_seeds) * 4 * 32 * 59 * 4;
  const double to_scale = to_seeds / 1000.0;
  vapr::core::Trace t;
  t.source_json = fmt_source(env, seeds, ik_seeds, to_seeds);
  t.invocations = {
      kernel("forward_kinematics", Phase::kIk, 5, {access(Tensor::kOutSpheres, Access::kWrite, ik)}),
      kernel("world_collision", Phase::kIk, 6,
             {access(Tensor::kOutSpheres, Access::kRead, ik), access(Tensor::kClosestPt, Access::kWrite, ik)}),
      kernel("forward_kinematics", Phase::kTrajopt, 45 * to_scale, {access(Tensor::kOutSpheres, Access::kWrite, to)}),
      kernel("swept_collision", Phase::kTrajopt, 90 * to_scale,
             {access(Tensor::kOutSpheres, Access::kRead, to), access(Tensor::kClosestPtSwept, Access::kWrite, to)}),
      kernel("backward_kinematics", Phase::kTrajopt, 45 * to_scale,
             {access(Tensor::kClosestPtSwept, Access::kRead, to)}),
  };
  fs::create_directories(kTmp / "traces");
  const fs::path path = kTmp / "traces" / (env + "_" + seeds + "_fp32.trace.json");
  std::ofstream(path) << vapr::core::trace_to_json(t);
  return path.string();
}

class SimulateCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    write_trace("box_panda", "default", 100, 200);
    write_trace("box_panda", "large", 2000, 1000);
    write_trace("cage_panda", "large", 2000, 1000);
  }
  static void TearDownTestSuite() { fs::remove_all(kTmp); }
  // Explicit inputs, never the repository's traces (they change as the lead commits them).
  static std::string args(const std::string& out, const std::string& extra = "") {
    // The synthetic traces test the model's mechanics, not the repository's committed fits.
    return "simulate --quiet --launch-fit none --batch-traces none --trace " + (kTmp / "traces").string() + " --out " +
           (kTmp / out).string() + " " + extra;
  }
};

TEST_F(SimulateCli, WritesReportsThatParseAndPrintsTheSummary) {
  const CommandResult r = run(args("out_default", "--device h100_sxm5_80gb rtx_2080_ti"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  // The default configuration is the shipped one; the table names devices and seed settings.
  EXPECT_NE(r.out.find("vapr_default"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rtx_2080_ti"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("trajopt"), std::string::npos) << r.out;
  const fs::path out = kTmp / "out_default";
  for (const char* name :
       {"simulate.md", "simulate.json", "speedups.csv", "phases.csv", "kernels.csv", "tensor_sizes.csv",
        "tensor_sizes_sweep.csv", "speedups.gp", "kernels.gp", "tensor_sizes.gp", "tensor_sizes.dat"})
    EXPECT_TRUE(fs::exists(out / name)) << name;
  const auto j = nlohmann::json::parse(read(out / "simulate.json"));
  EXPECT_EQ(j["schema"], "vapr.simulate/1");
  EXPECT_EQ(j["traces"].size(), 3u);
  EXPECT_EQ(j["traces"][0]["label"], "box_panda/default");
  EXPECT_EQ(j["configs"][0]["name"], "vapr_default");
  EXPECT_EQ(j["configs"][0]["tensors"]["out_spheres"], "fp16");
  EXPECT_EQ(j["configs"][0]["tensors"]["grad_out_spheres"], "e5m2");
  EXPECT_EQ(j["speedups"].size(), 2u * 2);  // devices x seed settings
  for (const auto& s : j["speedups"]) EXPECT_GT(s["whole"]["speedup"].get<double>(), 1.0) << s.dump();
  // kernels.csv: header plus one row per device x trace x (phase, kernel).
  const std::string csv = read(out / "kernels.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 3 * 5);
  EXPECT_NE(read(out / "simulate.md").find("## Tensor sizes against seeds"), std::string::npos);
}

TEST_F(SimulateCli, SpeedupMovesWithThePrecisionConfiguration) {
  const CommandResult r = run(args("out_configs", "--device h100_sxm5_80gb --precision fp16_all fp8_e4m3_all " + kRepo +
                                                      "/configs/precision/vapr_default.yaml"));
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const auto j = nlohmann::json::parse(read(kTmp / "out_configs" / "simulate.json"));
  std::map<std::string, double> large;
  for (const auto& s : j["speedups"])
    if (s["seeds"] == "large") large[s["config"].get<std::string>()] = s["whole"]["speedup"].get<double>();
  ASSERT_EQ(large.size(), 3u) << j["speedups"].dump();
  EXPECT_GT(large["fp16_all"], 1.1);
  EXPECT_GT(large["fp8_e4m3_all"], large["fp16_all"] * 1.05);
  // vapr_default (FP16 positions, FP8 gradients) lies between the two.
  EXPECT_GT(large["vapr_default"], large["fp16_all"]);
  EXPECT_LT(large["vapr_default"], large["fp8_e4m3_all"]);
  // The SM placement pays for conversions in issue slots; its numbers differ from the LSU's.
  const CommandResult sm = run(args("out_sm", "--device h100_sxm5_80gb --precision fp8_e4m3_all --placement sm"));
  ASSERT_EQ(sm.exit_code, 0) << sm.out;
  const auto js = nlohmann::json::parse(read(kTmp / "out_sm" / "simulate.json"));
  EXPECT_EQ(js["model"]["placement"], "sm");
  EXPECT_NE(js["speedups"][1]["whole"]["speedup"].get<double>(), large["fp8_e4m3_all"]);
}

TEST_F(SimulateCli, WithoutGnuplotWritesScriptsAndSaysSo) {
  const CommandResult r = run(args("out_nognuplot", "--device h200") + " --quiet", "PATH=/nonexistent");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const fs::path out = kTmp / "out_nognuplot";
  EXPECT_TRUE(fs::exists(out / "speedups.gp"));
  EXPECT_TRUE(fs::exists(out / "speedups.dat"));
  EXPECT_FALSE(fs::exists(out / "speedups.png"));
  EXPECT_NE(read(out / "simulate.md").find("gnuplot not found on PATH"), std::string::npos);
  // Not quiet: the note reaches stderr too.
  const CommandResult loud = run(
      "simulate --trace " + (kTmp / "traces").string() + " --device h200 --out " + (kTmp / "out_nognuplot2").string(),
      "PATH=/nonexistent");
  ASSERT_EQ(loud.exit_code, 0) << loud.out;
  EXPECT_NE(loud.out.find("note: gnuplot not found"), std::string::npos) << loud.out;
  EXPECT_NE(loud.out.find("simulate: box_panda/large"), std::string::npos) << loud.out;
}

TEST_F(SimulateCli, WithoutTracesSaysWhereTheyGoAndHowToPointAtOne) {
  // A checkout (it has traces/) whose traces/h100/ is not there yet: the default lookup.
  const fs::path root = kTmp / "checkout_without_traces";
  fs::create_directories(root / "traces");
  const CommandResult r = run("simulate --out " + (root / "out").string(), "cd " + root.string() + " &&");
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("no traces: " + (root / "traces" / "h100").string() + " does not exist"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("traces/h100/<env>_<seeds>_fp32.trace.json"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pass --trace FILE|DIR"), std::string::npos) << r.out;
}

// {traces} and {bad} stand for this process's folders (test names must not change per run).
struct BadSimulate {
  std::string args;
  std::string message_part;
};
std::string expand(std::string text) {
  for (const auto& [token, path] :
       {std::pair<std::string, fs::path>{"{traces}", kTmp / "traces"}, {"{bad}", kTmp / "bad"}})
    for (size_t at; (at = text.find(token)) != std::string::npos;) text.replace(at, token.size(), path.string());
  return text;
}
void PrintTo(const BadSimulate& b, std::ostream* os) { *os << b.args; }
class SimulateCliBadInput : public SimulateCli, public ::testing::WithParamInterface<BadSimulate> {};

TEST_P(SimulateCliBadInput, FailsWithAClearLine) {
  fs::create_directories(kTmp / "bad");
  std::ofstream(kTmp / "bad" / "cut_fp32.trace.json")
      << read(kTmp / "traces" / "box_panda_large_fp32.trace.json").substr(0, 200);
  std::ofstream(kTmp / "bad" / "bad_precision.yaml") << "schema: vapr.precision/1\ntensors:\n  out_vecs: e5m2\n";
  fs::create_directories(kTmp / "bad" / "empty");
  const CommandResult r = run("simulate --quiet --out " + (kTmp / "bad_out").string() + " " + expand(GetParam().args));
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(expand(GetParam().message_part)), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_FALSE(fs::exists(kTmp / "bad_out" / "simulate.json"));
}

const std::string kTraces = "--trace {traces} ";
const std::string kBad = "{bad}";

INSTANTIATE_TEST_SUITE_P(
    Table, SimulateCliBadInput,
    ::testing::Values(
        BadSimulate{kTraces + "--device no_such_gpu", "device 'no_such_gpu': no such profile (shipped: h100_sxm5_80gb"},
        BadSimulate{"--trace " + kBad + "/cut_fp32.trace.json", "cut_fp32.trace.json: malformed JSON at byte "},
        BadSimulate{"--trace " + kBad + "/missing_fp32.trace.json",
                    "--trace " + kBad + "/missing_fp32.trace.json: no such file"},
        BadSimulate{"--trace " + kBad + "/empty", "no FP32 traces (*fp32*.trace.json[.gz]) in this folder"},
        BadSimulate{kTraces + "--precision " + kBad + "/bad_precision.yaml", "bad_precision.yaml: line 3"},
        BadSimulate{kTraces + "--precision no_such_config", "--precision no_such_config: no such file, nor a shipped"},
        BadSimulate{kTraces + "--converter " + kBad + "/none.json", "none.json: cannot read converter timing"},
        BadSimulate{kTraces + "--overlap nan", "--overlap nan: expected a finite number in [0, 1]"},
        BadSimulate{kTraces + "--l2-fraction inf", "--l2-fraction inf: expected a finite number"},
        BadSimulate{kTraces + "--launch-us -1", "--launch-us -1: expected a finite number"},
        BadSimulate{kTraces + "--trace-device no_such_gpu", "device 'no_such_gpu': no such profile"}));

}  // namespace
