// `vapr simulate`'s engine and report files on a small synthetic FP32 trace: source fields,
// device inference, speedups that follow the configuration, tensor sizes that scale with
// seeds, and report files that exist and parse (gnuplot present, absent or failing).
#include "vapr/gpu_model/simulation.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/plot.h"
#include "vapr/gpu_model/simulation_report.h"

namespace vapr::gpu_model {
namespace {

namespace fs = std::filesystem;
using core::Access;
using core::Phase;
using core::Tensor;

constexpr uint64_t kLineSearch = 4, kHorizon = 32, kSpheres = 59;

core::TensorAccess fp32(Tensor t, Access a, uint64_t values) { return {t, a, values, values * 4, 1.0}; }

core::KernelInvocation kernel(const char* name, Phase phase, double time_us, std::vector<core::TensorAccess> tensors) {
  core::KernelInvocation k;
  k.kernel = name;
  k.phase = phase;
  k.time_us = time_us;
  k.repeat = 5;
  k.tensors = std::move(tensors);
  return k;
}

// IK over [B,S,4] and trajectory optimisation over [B,H,S,4], B = seeds x line-search points.
// The trajopt tensors (121 MB at FP32 with 1000 seeds) stream past any L2, and the times are
// near what the H100's bandwidth allows, so the kernels are memory-bound.
core::Trace synthetic_trace(const std::string& source, int ik_seeds = 500, int to_seeds = 1000) {
  const uint64_t ik = ik_seeds * kLineSearch * kSpheres * 4, to = to_seeds * kLineSearch * kHorizon * kSpheres * 4;
  core::Trace t;
  t.source_json = source;
  t.invocations = {
      kernel("forward_kinematics", Phase::kIk, 5, {fp32(Tensor::kOutSpheres, Access::kWrite, ik)}),
      kernel("world_collision", Phase::kIk, 6,
             {fp32(Tensor::kOutSpheres, Access::kRead, ik), fp32(Tensor::kClosestPt, Access::kWrite, ik)}),
      kernel("graph_plan", Phase::kGeometric, 200, {}),
      kernel("forward_kinematics", Phase::kTrajopt, 45, {fp32(Tensor::kOutSpheres, Access::kWrite, to)}),
      kernel("swept_collision", Phase::kTrajopt, 90,
             {fp32(Tensor::kOutSpheres, Access::kRead, to), fp32(Tensor::kClosestPtSwept, Access::kWrite, to)}),
      kernel("gradient_sum", Phase::kTrajopt, 90,
             {fp32(Tensor::kClosestPtSwept, Access::kRead, to), fp32(Tensor::kGradOutSpheres, Access::kWrite, to)}),
      kernel("backward_kinematics", Phase::kTrajopt, 45, {fp32(Tensor::kGradOutSpheres, Access::kRead, to)}),
  };
  return t;
}

const char* kSource =
    R"({"gpu": "NVIDIA H100 80GB HBM3", "env": "box_panda", "seeds": "large", "ik_seeds": 500, "to_seeds": "1000", "storage": "fp32"})";

// One folder per process: CTest runs each test as its own process, several at a time.
fs::path temp_dir() {
  const fs::path dir = fs::path(::testing::TempDir()) / ("simulation_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// ... removed when the process's tests are done.
class RemoveTempDir : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(temp_dir()); }
};
[[maybe_unused]] ::testing::Environment* const kRemoveTempDir = ::testing::AddGlobalTestEnvironment(new RemoveTempDir);

std::string write_trace(const std::string& name, const core::Trace& t) {
  const std::string path = (temp_dir() / name).string();
  std::ofstream(path) << core::trace_to_json(t);
  return path;
}

SimulationConfig all(const char* name, const char* format) {
  SimulationConfig c;
  c.config.name = name;
  for (auto& f : c.config.formats) f = core::parse_format(format);
  return c;  // the model's default converter cost
}

SimulationInputs inputs(std::vector<SimulationConfig> configs) {
  SimulationInputs in;
  in.traces.push_back(load_simulation_trace(write_trace("box_panda_large_fp32.trace.json", synthetic_trace(kSource))));
  in.configs = std::move(configs);
  in.devices = {find_device_profile("h100_sxm5_80gb"), find_device_profile("jetson_agx_orin_maxn")};
  return in;
}

const SpeedupRow& row(const SimulationResult& r, size_t device, size_t config) {
  for (const SpeedupRow& s : r.speedups)
    if (s.device == device && s.config == config) return s;
  throw std::runtime_error("no such row");
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Simulation, ReadsTheTraceSourceFields) {
  const SimulationTrace t = load_simulation_trace(write_trace("a_fp32.trace.json", synthetic_trace(kSource)));
  EXPECT_EQ(t.label, "box_panda/large");
  EXPECT_EQ(t.env, "box_panda");
  EXPECT_EQ(t.ik_seeds, 500);   // a number in the file
  EXPECT_EQ(t.to_seeds, 1000);  // a string in the file
  EXPECT_EQ(t.measured_on.name, "h100_sxm5_80gb");
  // Without env the label is the file name; --trace-device overrides the GPU.
  const SimulationTrace bare = load_simulation_trace(
      write_trace("bare_fp32.trace.json", synthetic_trace(R"({"gpu": "NVIDIA H200"})")), "rtx_2080_ti");
  EXPECT_EQ(bare.label, "bare_fp32");
  EXPECT_EQ(bare.ik_seeds, 0);
  EXPECT_EQ(bare.measured_on.name, "rtx_2080_ti");
}

TEST(Simulation, InfersTheTraceDevice) {
  EXPECT_EQ(infer_trace_device("NVIDIA H100 80GB HBM3", "x.json"), "h100_sxm5_80gb");
  EXPECT_EQ(infer_trace_device("NVIDIA H200", "x.json"), "h200");
  EXPECT_EQ(infer_trace_device("NVIDIA GeForce RTX 2080 Ti", "x.json"), "rtx_2080_ti");
  EXPECT_EQ(infer_trace_device("", "traces/h100/box_panda_default_fp32.trace.json"), "h100_sxm5_80gb");
  EXPECT_EQ(infer_trace_device("", "elsewhere/x.json"), "");
  EXPECT_EQ(infer_trace_device("Orin (nvgpu)", "traces/h100/x.json"),
            "");  // a named GPU is never overridden by the folder
}

TEST(Simulation, BadTracesNameTheFileAndField) {
  auto message = [](const std::string& path, const char* device = "") -> std::string {
    try {
      load_simulation_trace(path, device);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  const std::string fp16 = write_trace("x_fp16.trace.json", synthetic_trace(R"({"gpu": "H100", "storage": "fp16"})"));
  EXPECT_NE(message(fp16).find("x_fp16.trace.json: /source/storage: 'fp16': simulate calibrates on FP32"),
            std::string::npos)
      << message(fp16);
  const std::string a100 = write_trace("a100_fp32.trace.json", synthetic_trace(R"({"gpu": "NVIDIA A100"})"));
  EXPECT_NE(message(a100).find("names no shipped device profile; pass --trace-device"), std::string::npos)
      << message(a100);
  EXPECT_NE(message(a100, "nosuch").find("device 'nosuch': no such profile"), std::string::npos)
      << message(a100, "nosuch");
  const std::string seeds = write_trace("s_fp32.trace.json", synthetic_trace(R"({"gpu": "H100", "ik_seeds": "many"})"));
  EXPECT_NE(message(seeds).find("/source/ik_seeds: 'many' is not a positive seed count"), std::string::npos)
      << message(seeds);
  std::string text = core::trace_to_json(synthetic_trace(kSource));
  std::ofstream(temp_dir() / "cut_fp32.trace.json") << text.substr(0, text.size() / 2);
  EXPECT_NE(message((temp_dir() / "cut_fp32.trace.json").string()).find("malformed JSON at byte"), std::string::npos);
  // Tensor bytes that are not FP32 (a trace captured with FP16 storage but labelled fp32).
  core::Trace half = synthetic_trace(kSource);
  half.invocations[0].tensors[0].bytes /= 2;
  SimulationInputs in = inputs({all("fp16", "fp16")});
  in.traces[0] = load_simulation_trace(write_trace("half_fp32.trace.json", half));
  try {
    simulate(in);
    FAIL() << "expected a TraceError";
  } catch (const TraceError& e) {
    EXPECT_NE(std::string(e.what()).find("half_fp32.trace.json: /invocations/0: tensor 'out_spheres'"),
              std::string::npos)
        << e.what();
  }
}

TEST(Simulation, SpeedupFollowsTheConfiguration) {
  const SimulationResult r = simulate(
      inputs({all("fp32", "fp32"), all("fp16_all", "fp16"), all("e4m3_all", "e4m3fn"), all("e2m1_all", "e2m1fn")}));
  ASSERT_EQ(r.runs.size(), 1u * 2 * 4);
  ASSERT_EQ(r.speedups.size(), 2u * 4);
  for (size_t d = 0; d < 2; ++d) {
    EXPECT_NEAR(row(r, d, 0).speedup(), 1.0, 1e-9);  // FP32 is FP32
    EXPECT_GT(row(r, d, 1).speedup(), 1.2);          // memory-bound: half the bytes
    EXPECT_GT(row(r, d, 2).speedup(), row(r, d, 1).speedup());
    EXPECT_GT(row(r, d, 3).speedup(), row(r, d, 2).speedup());
    // The geometric phase touches no tensor: unchanged.
    EXPECT_NEAR(row(r, d, 2).phase_speedup(Phase::kGeometric), 1.0, 1e-9);
    EXPECT_GT(row(r, d, 2).phase_speedup(Phase::kTrajopt), 1.2);
  }
  // On the trace's own device the model's FP32 reproduces the measured times.
  for (const SimulationRun& run : r.runs) {
    if (run.device != 0) continue;
    for (const KernelPrediction& k : run.prediction.kernels)
      EXPECT_NEAR(k.fp32_us, k.measured_us, 1e-6 * k.measured_us);
  }
  EXPECT_EQ(row(r, 0, 0).group, "large");
}

TEST(Simulation, ConverterAndPlacementMoveThePrediction) {
  SimulationInputs in = inputs({all("e4m3_all", "e4m3fn"), all("e4m3_slow", "e4m3fn")});
  in.configs[1].converter.values_per_cycle_per_sm = 0.5;  // a converter slower than DRAM
  const SimulationResult lsu = simulate(in);
  EXPECT_LT(row(lsu, 0, 1).speedup(), row(lsu, 0, 0).speedup());
  in.options.placement = Placement::kSmInstructions;
  in.configs[0].converter.sm_issue_slots_per_value = 200;  // conversions dominate the compute part
  const SimulationResult sm = simulate(in);
  EXPECT_LT(row(sm, 0, 0).speedup(), row(lsu, 0, 0).speedup());
}

TEST(Simulation, TensorSizesScaleWithSeeds) {
  const SimulationResult r = simulate(inputs({all("e4m3_all", "e4m3fn")}));
  // Footprints: the largest access per phase and tensor; IK's seeds are ik_seeds.
  bool saw_ik_out_spheres = false;
  for (const TensorFootprint& f : r.footprints)
    if (f.phase == Phase::kIk && f.tensor == Tensor::kOutSpheres) {
      saw_ik_out_spheres = true;
      EXPECT_EQ(f.seeds, 500);
      EXPECT_EQ(f.elements, 500 * kLineSearch * kSpheres * 4);
    }
  EXPECT_TRUE(saw_ik_out_spheres);
  // The sweep scales values per seed: [B,H,S,4] with B = seeds x line-search points.
  const std::vector<int> counts = sweep_seed_counts(r.inputs.traces);
  EXPECT_NE(std::find(counts.begin(), counts.end(), 1), counts.end());
  EXPECT_NE(std::find(counts.begin(), counts.end(), 10000), counts.end());
  EXPECT_NE(std::find(counts.begin(), counts.end(), 500), counts.end());  // the trace's own seeds
  int checked = 0;
  for (const SweepPoint& s : r.sweep)
    if (s.phase == Phase::kTrajopt && s.tensor == Tensor::kClosestPtSwept && (s.seeds == 10 || s.seeds == 2000)) {
      EXPECT_DOUBLE_EQ(s.elements, static_cast<double>(s.seeds * kLineSearch * kHorizon * kSpheres * 4));
      ++checked;
    }
  EXPECT_EQ(checked, 2);
  // Traces without seed counts still simulate, with no sweep.
  SimulationInputs bare = inputs({all("e4m3_all", "e4m3fn")});
  bare.traces[0] = load_simulation_trace(write_trace("bare2_fp32.trace.json", synthetic_trace(R"({"gpu": "H100"})")));
  const SimulationResult nb = simulate(bare);
  EXPECT_TRUE(nb.sweep.empty());
  EXPECT_EQ(nb.speedups[0].group, "all");
}

TEST(Simulation, ReportFilesExistAndParse) {
  const SimulationResult r = simulate(inputs({all("fp16_all", "fp16"), all("e4m3_all", "e4m3fn")}));
  SimulationReportOptions o;
  o.out_dir = temp_dir() / "simulate_report_no_gnuplot";
  fs::remove_all(o.out_dir);
  o.command = "test";
  const SimulationReportFiles files = write_simulation_report(r, o);
  for (const char* name : {"simulate.md", "simulate.json", "speedups.csv", "phases.csv", "kernels.csv",
                           "tensor_sizes.csv", "tensor_sizes_sweep.csv", "speedups.gp", "speedups.dat", "kernels.gp",
                           "kernels.dat", "tensor_sizes.gp", "tensor_sizes.dat"})
    EXPECT_TRUE(fs::exists(o.out_dir / name)) << name;
  EXPECT_FALSE(fs::exists(o.out_dir / "speedups.png"));
  ASSERT_EQ(files.notes.size(), 1u);
  EXPECT_NE(files.notes[0].find("gnuplot not found"), std::string::npos);

  const auto j = nlohmann::json::parse(read(o.out_dir / "simulate.json"));
  EXPECT_EQ(j["schema"], "vapr.simulate/1");
  ASSERT_EQ(j["speedups"].size(), 4u);
  EXPECT_EQ(j["speedups"][0]["device"], "h100_sxm5_80gb");
  EXPECT_NEAR(j["speedups"][0]["whole"]["speedup"].get<double>(), row(r, 0, 0).speedup(), 1e-9);
  EXPECT_EQ(j["configs"][1]["tensors"]["closest_pt"], "e4m3fn");
  EXPECT_EQ(j["runs"][0]["kernels"].size(), 7u);  // (phase, kernel) pairs: forward_kinematics twice
  EXPECT_FALSE(j["tensor_size_sweep"].empty());

  const std::string csv = read(o.out_dir / "speedups.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')).substr(0, 44), "device,config,seeds,traces,fp32_us,predicted");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 4);
  const std::string md = read(o.out_dir / "simulate.md");
  EXPECT_NE(md.find("| h100_sxm5_80gb | e4m3_all | large | 1 |"), std::string::npos);
  EXPECT_NE(md.find("gnuplot not found"), std::string::npos);
  // The plot scripts name their data and mark each L2 size once.
  const std::string gp = read(o.out_dir / "tensor_sizes.gp");
  EXPECT_NE(gp.find("L2 50 MiB: h100_sxm5_80gb"), std::string::npos);
  EXPECT_NE(gp.find("L2 4 MiB: jetson_agx_orin_maxn"), std::string::npos);

  const std::string summary = simulation_summary(r);
  EXPECT_NE(summary.find("jetson_agx_orin_maxn"), std::string::npos);
  EXPECT_NE(summary.find("trajopt"), std::string::npos);
}

// Two batch sizes, given largest first: at 5 / 10 seeds every tensor stays in L2 and the kernels'
// fixed times are compute, so nothing gains; at 500 / 1000 the trajopt tensors stream and E4M3
// gains. The table names the first batch size that gains 5%, per placement and item.
TEST(Simulation, NamesTheBatchSizeThatFirstGains) {
  SimulationInputs in = inputs({all("e4m3_all", "e4m3fn")});
  const char* small_source =
      R"({"gpu": "NVIDIA H100 80GB HBM3", "env": "box_panda", "ik_seeds": 5, "to_seeds": 10, "storage": "fp32"})";
  in.batch_traces = {in.traces[0],
                     load_simulation_trace(write_trace("small_fp32.trace.json", synthetic_trace(small_source, 5, 10)))};
  const SimulationResult r = simulate(in);
  ASSERT_EQ(r.inputs.batch_traces.size(), 2u);
  EXPECT_EQ(r.inputs.batch_traces[0].ik_seeds, 5);  // sorted by seeds
  auto speedup = [&](size_t trace, Placement placement, const std::string& item) {
    for (const BatchGainPoint& b : r.batch_gain)
      if (b.trace == trace && b.device == 0 && b.placement == placement && b.item == item) return b.speedup();
    ADD_FAILURE() << "no point " << trace << " " << item;
    return 0.0;
  };
  for (const Placement p : {Placement::kLoadStoreUnit, Placement::kSmInstructions}) {
    EXPECT_LT(speedup(0, p, "trajopt"), kFirstGainSpeedup);
    EXPECT_GT(speedup(1, p, "trajopt"), kFirstGainSpeedup);
    EXPECT_GT(speedup(1, p, "run"), 1.0);
  }
  // Conversion in SM instructions costs issue slots the LSU unit does not.
  EXPECT_GT(speedup(1, Placement::kLoadStoreUnit, "trajopt"), speedup(1, Placement::kSmInstructions, "trajopt"));
  // A tensor kernel row adds its calls of every phase (forward_kinematics runs in IK and trajopt).
  double fk_fp32 = 0;
  for (const KernelPrediction& k : TrafficModel(in.traces[0].measured_on, in.devices[0], ModelOptions{})
                                       .predict(in.traces[0].trace, in.configs[0].config)
                                       .kernels)
    if (k.kernel == "forward_kinematics") fk_fp32 += k.fp32_us;
  for (const BatchGainPoint& b : r.batch_gain)
    if (b.trace == 1 && b.device == 0 && b.item == "forward_kinematics") {
      EXPECT_NEAR(b.fp32_us, fk_fp32, 1e-9);
    }

  SimulationReportOptions o;
  o.out_dir = temp_dir() / "simulate_report_batch";
  fs::remove_all(o.out_dir);
  o.command = "test";
  write_simulation_report(r, o);
  const std::string md = read(o.out_dir / "simulate.md");
  EXPECT_NE(md.find("## Batch size at which the configuration first gains 5%"), std::string::npos);
  // h100, lsu: the whole run and trajopt gain first at 500 / 1000; world collision (IK, in L2) never does.
  const size_t h100_lsu = md.find("| h100_sxm5_80gb | lsu |");
  ASSERT_NE(h100_lsu, std::string::npos);
  const std::string line = md.substr(h100_lsu, md.find('\n', h100_lsu) - h100_lsu);
  EXPECT_NE(line.find("| 500/1000 ("), std::string::npos) << line;
  EXPECT_NE(line.find("| none ("), std::string::npos) << line;
  const std::string csv = read(o.out_dir / "batch_gain.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "device,config,placement,env,ik_seeds,to_seeds,item,fp32_us,predicted_us,speedup");
  EXPECT_EQ(static_cast<size_t>(std::count(csv.begin(), csv.end(), '\n')), 1 + r.batch_gain.size());
  const auto j = nlohmann::json::parse(read(o.out_dir / "simulate.json"));
  EXPECT_EQ(j["batch_gain"].size(), r.batch_gain.size());
  EXPECT_TRUE(fs::exists(o.out_dir / "batch_gain.gp"));
}

TEST(Simulation, FailingGnuplotIsANoteNotAnError) {
  const SimulationResult r = simulate(inputs({all("fp16_all", "fp16")}));
  SimulationReportOptions o;
  o.out_dir = temp_dir() / "simulate_report_bad_gnuplot";
  o.gnuplot = "/bin/false";
  const SimulationReportFiles files = write_simulation_report(r, o);
  ASSERT_EQ(files.notes.size(), 3u);  // one per plot
  EXPECT_NE(files.notes[0].find("gnuplot failed on speedups.gp"), std::string::npos) << files.notes[0];
  EXPECT_FALSE(fs::exists(o.out_dir / "speedups.png"));
  EXPECT_TRUE(fs::exists(o.out_dir / "simulate.json"));
}

// Whichever this machine has: with gnuplot (scripts/setup installs it) the PNGs are written
// under a temporary name and renamed; without it the report says so.
TEST(Simulation, PlotsFollowWhetherGnuplotIsInstalled) {
  const SimulationResult r = simulate(inputs({all("fp16_all", "fp16")}));
  SimulationReportOptions o;
  o.out_dir = temp_dir() / "simulate_report_gnuplot";
  o.gnuplot = vapr::find_gnuplot();
  const SimulationReportFiles files = write_simulation_report(r, o);
  for (const char* png : {"speedups.png", "kernels.png", "tensor_sizes.png"}) {
    EXPECT_EQ(fs::exists(o.out_dir / png), !o.gnuplot.empty()) << png;
    if (!o.gnuplot.empty()) {
      EXPECT_EQ(read(o.out_dir / png).substr(1, 3), "PNG") << png;
    }
    EXPECT_FALSE(fs::exists(o.out_dir / (std::string(png) + ".tmp")));
  }
  if (o.gnuplot.empty()) {
    ASSERT_EQ(files.notes.size(), 1u);
    EXPECT_NE(files.notes[0].find("gnuplot not found"), std::string::npos);
  } else {
    EXPECT_TRUE(files.notes.empty()) << files.notes[0];
  }
}

}  // namespace
}  // namespace vapr::gpu_model
