// `vapr plan-bench`: the motion planner on MotionBenchMaker problems (planner/motion/
// plan_bench.h): success rates with and without the grasp-target rule, planning-time
// percentiles, attempts, path length and motion time per environment and overall, under one
// or more precision x seed-setting runs; prints the table, writes JSON/CSV/markdown/plot files.
#include <fmt/format.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/options.h"
#include "vapr/parallel/communicator.h"
#include "vapr/parallel/same_inputs.h"
#include "vapr/planner/motion/plan_bench.h"
#include "vapr/core/data_dir.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/provenance.h"

namespace vapr::cli {
namespace {

using planner::motion::BenchOptions;
using planner::motion::BenchRun;

/// fp32 | fp16 (native half storage of all five tensors) | e4m3 / e5m2 (native FP8 storage) |
/// fake:<format> (fake quantisation of all five) | a vapr.precision/1 file (fake quantisation).
BenchRun parse_precision(const std::string& text) {
  BenchRun run;
  run.precision_name = text;
  if (text == "fp32") return run;
  if (text == "fp16" || text == "e4m3" || text == "e5m2") {
    run.precision = core::uniform_precision(
        core::parse_format(text == "fp16" ? "fp16" : (text == "e4m3" ? "e4m3fn" : "e5m2")), text);
    run.storage = planner::StorageMode::kNative;
    return run;
  }
  if (text.rfind("fake:", 0) == 0) {
    run.precision = core::uniform_precision(core::parse_format(text.substr(5)), text);
    return run;
  }
  if (std::filesystem::exists(text)) {
    run.precision = core::load_precision_config(text);
    run.precision_name = std::filesystem::path(text).stem().string();
    return run;
  }
  throw ConfigError(
      fmt::format("--precision {}: expected fp32, fp16, e4m3, e5m2, fake:<format> or a precision file", text));
}

// What every rank's share depends on; the ranks compare it before planning.
parallel::Inputs bench_inputs(const BenchOptions& o, const std::vector<std::string>& precisions) {
  parallel::Inputs inputs{{"binary", parallel::executable_hash()},
                          {"command line", command_line()},
                          {"dataset " + o.dataset.string(), content_hash(o.dataset)},
                          {"robot data", parallel::folder_hash(vapr::data_dir() / "robots" / "franka")}};
  for (const std::string& p : precisions)
    if (std::filesystem::is_regular_file(p)) inputs.push_back({"precision file " + p, content_hash(p)});
  return inputs;
}

// plan-bench over MPI ranks: each rank plans every N-th problem of the benchmark's order on
// its host's GPU (host rank), every rank sends its share to every other, and rank 0 writes the
// one report, the same as one process's but for times. An error on any rank stops every
// rank, naming the rank.
void plan_bench_on_ranks(BenchOptions& o, const std::vector<std::string>& precisions, parallel::Communicator& ranks) {
  if (!o.trace_dir.empty())
    throw ConfigError(
        "plan-bench: --trace-dir captures one trace per run and environment in one process; run it "
        "without mpirun");
  parallel::require_same_inputs(ranks, [&] { return bench_inputs(o, precisions); });
  o.shard_index = ranks.rank();
  o.shard_count = ranks.size();
  o.host_rank = ranks.host_rank();
  o.progress = o.progress && ranks.rank() == 0;  // rank 0's lines stand for its share
  std::string mine;
  try {
    mine = "R" + planner::motion::encode_bench_shard(planner::motion::run_plan_bench(o));
  } catch (const std::exception& e) {
    mine = std::string("E") + e.what();
  }
  const std::vector<std::string> shards = ranks.all_gather(mine);
  for (size_t r = 0; r < shards.size(); ++r)
    if (shards[r].empty() || shards[r][0] != 'R')
      throw vapr::Error(
          fmt::format("rank {}: {}", r, shards[r].empty() ? std::string("no report") : shards[r].substr(1)));
  if (ranks.rank() != 0) return;
  std::vector<planner::motion::BenchReport> reports;
  for (const std::string& shard : shards) reports.push_back(planner::motion::decode_bench_shard(shard.substr(1)));
  const planner::motion::BenchReport report = planner::motion::merge_bench_shards(std::move(reports), o);
  planner::motion::write_bench_outputs(report, o);
  std::fputs(planner::motion::bench_markdown(report, o).c_str(), stdout);
}

}  // namespace

void add_plan_bench_command(CLI::App& app) {
  auto opts = std::make_shared<BenchOptions>();
  auto precisions = std::make_shared<std::vector<std::string>>();
  auto seeds = std::make_shared<std::vector<std::string>>();
  auto out = std::make_shared<std::string>();
  auto dataset = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand("plan-bench", "Plan MotionBenchMaker problems and report success and time");
  cmd->add_option("--dataset", *dataset, "MotionBenchMaker problem file (mb_set.json schema)")->required();
  cmd->add_option("--envs", opts->envs, "environments (problem sets) to run; default all");
  add_whole_option(cmd, "--problems", &opts->problems, 0, 1000000, "problems per environment (0: all)");
  cmd->add_option("--precision", *precisions,
                  "fp32 | fp16 | e4m3 | e5m2 (native storage) | fake:<format> | precision file; several: one run each");
  cmd->add_option("--seeds", *seeds, "default | large; several: one run each");
  cmd->add_option("--backend", opts->backend, "cpu | cuda")->check(CLI::IsMember({"cpu", "cuda"}));
  cmd->add_option("--out", *out, "output prefix: PREFIX.json .csv .md _times.dat _times.gp");
  using namespace planner_limits;
  add_whole_option(cmd, "--ik-seeds", &opts->ik_seeds_override, 0, kIkSeeds, "override the seed setting's IK seeds");
  add_whole_option(cmd, "--to-seeds", &opts->to_seeds_override, 0, kToSeeds, "override the seed setting's TO seeds");
  add_whole_option(cmd, "--attempts", &opts->planner.max_attempts, 1, kAttempts, "attempts with fresh seeds");
  add_whole_option(cmd, "--ik-iterations", &opts->planner.ik_iterations, 1, kIterations, "L-BFGS iterations of IK");
  add_whole_option(cmd, "--to-iterations", &opts->planner.to_iterations, 1, kIterations,
                   "L-BFGS iterations of trajectory optimisation");
  add_finite_option(cmd, "--sphere-buffer", &opts->sphere_buffer, -kSphereBufferM, kSphereBufferM,
                    "sphere buffer of the validator and the checks (m, in [-0.1, 0.1])");
  add_whole_option(cmd, "--seed", &opts->planner.seed, 0, INT64_MAX, "random key of the seeds");
  cmd->add_option_function<std::string>(
         "--checks", [opts](const std::string& v) { opts->planner.check_precision = v == "quantized"; },
         "feasibility checks: quantized (default: the precision applies to every read of the five tensors) or fp32 "
         "(the precision applies to the optimisers only)")
      ->check(CLI::IsMember({"quantized", "fp32"}));
  add_finite_option(cmd, "--ik-buffer", &opts->planner.ik_buffer, -0.05, 0.05,
                    "IK's sphere buffer in its collision cost (m, default 0.002)");
  add_finite_option(cmd, "--limit-margin", &opts->planner.limit_margin, 0, 0.2,
                    "margin inside the joint limits that the limit cost keeps (rad, default 0.01)");
  add_finite_option(cmd, "--time-limit", &opts->time_limit_s, 0, 1e9,
                    "seconds; plan no new problem after this (0: none)");
  cmd->add_option("--formats", opts->formats, "files to write: json csv md plot (default all)")
      ->delimiter(',')
      ->check(CLI::IsMember({"json", "csv", "md", "plot"}));
  cmd->add_flag("--skip-marked", opts->skip_marked,
                "skip problems marked by a negative collision_buffer_ik, as CuRobo's benchmark does (default: plan "
                "them; the validator judges)");
  cmd->add_flag(
      "--no-geometric", [opts](int64_t) { opts->planner.geometric = false; }, "no graph seeding");
  cmd->add_flag(
      "--no-kernel-timing", [opts](int64_t) { opts->planner.kernel_timing = false; },
      "time phases only (no events around every kernel)");
  cmd->add_option("--trace-dir", opts->trace_dir,
                  "capture traces: time and record every kernel call, write DIR/<env>_<seeds>_<storage>.trace.json "
                  "per run and environment (planning times become instrumented)");
  cmd->add_option("--dump-tensors", opts->dump_dir,
                  "with --trace-dir: tensor samples of each FP32 run's first problem per environment and the "
                  "backend's fake-quant outputs for every catalog format, in DIR/<env>_<seeds>_fp32/ "
                  "(for vapr rtl-verify --replay)");
  add_whole_option(cmd, "--dump-values", &opts->dump_values, 1, 1 << 24,
                   "values per (phase, tensor) sample of --dump-tensors");
  cmd->add_flag(
      "--quiet", [opts](int64_t) { opts->progress = false; }, "no per-problem lines on stderr");
  cmd->callback([opts, precisions, seeds, out, dataset] {
    opts->dataset = *dataset;
    opts->out_prefix = *out;
    opts->command = command_line();
    const std::vector<std::string> ps = precisions->empty() ? std::vector<std::string>{"fp32"} : *precisions;
    const std::vector<std::string> ss = seeds->empty() ? std::vector<std::string>{"default"} : *seeds;
    for (const std::string& s : ss) {
      if (s != "default" && s != "large") throw ConfigError("--seeds " + s + ": expected default or large");
      for (const std::string& p : ps) {
        BenchRun run = parse_precision(p);
        run.seeds = s;
        opts->runs.push_back(run);
      }
    }
    // Started by mpirun with several ranks: the problems are shared out (one process: as ever).
    parallel::Communicator& ranks = parallel::world();
    if (ranks.distributed()) return plan_bench_on_ranks(*opts, ps, ranks);
    const planner::motion::BenchReport report = planner::motion::run_plan_bench(*opts);
    planner::motion::write_bench_outputs(report, *opts);
    std::fputs(planner::motion::bench_markdown(report, *opts).c_str(), stdout);
  });
}
VAPR_REGISTER_COMMAND(130, add_plan_bench_command);

}  // namespace vapr::cli
