// The MotionBenchMaker benchmark runner behind `vapr plan-bench`: plans every selected problem
// under one or more runs (precision x seed setting), judges each trajectory with the
// independent validator with and without the grasp-target rule, and summarises per
// environment and overall (success rates, planning-time percentiles, attempts, path length,
// motion time, phase and kernel times). Writes PREFIX.json, PREFIX.csv (one row per problem
// and run), PREFIX.md (tables), PREFIX_times.dat and PREFIX_times.gp (gnuplot: planning-time
// distribution), each atomically.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vapr/planner/motion/motion_planner.h"
#include "vapr/planner/motion/validator.h"

namespace vapr::planner::motion {

struct BenchRun {
  std::string precision_name = "fp32";  ///< label
  core::PrecisionConfig precision;
  StorageMode storage = StorageMode::kFakeQuant;
  std::string seeds = "default";  ///< default | large
};

struct BenchOptions {
  std::filesystem::path dataset;
  std::vector<std::string> envs;  ///< empty: all sets in the file
  int problems = 0;               ///< per environment, 0: all
  std::vector<BenchRun> runs;
  std::string backend = "cpu";
  std::filesystem::path out_prefix;                  ///< empty: no files
  PlannerOptions planner;                            ///< seeds and precision are set per run
  double sphere_buffer = 0.0;                        ///< the validator's (and the planner checks') sphere buffer
  bool progress = true;                              ///< one line per problem on stderr
  bool skip_marked = false;                          ///< skip problems with a negative collision_buffer_ik (world.h)
  int ik_seeds_override = 0, to_seeds_override = 0;  ///< > 0: replace the seed setting's counts
  double time_limit_s = 0;                           ///< > 0: plan no new problem after this much wall time
  std::vector<std::string> formats = {"json", "csv", "md", "plot"};  ///< files to write
  /// Non-empty: trace capture (traces/README.md). Every kernel call is timed and recorded, and
  /// each run writes one vapr.trace/1 file per environment, folded over repeated iterations:
  /// DIR/<env>_<seeds>_<storage>.trace.json. Planning times of such a run are instrumented.
  std::filesystem::path trace_dir;
  /// Non-empty (with trace_dir): tensor samples of the first problem of each FP32 run and
  /// environment with the backend's fake-quant outputs (tensor_dump.h), in
  /// DIR/<env>_<seeds>_fp32/, dump_values values per (phase, tensor).
  std::filesystem::path dump_dir;
  int dump_values = 4096;
  std::string command;  ///< the command line, recorded in traces
  /// Sharding over processes (MPI ranks): of the benchmark's problems in its order (run,
  /// environment, problem), this process plans those at positions p with p % shard_count ==
  /// shard_index, and merge_bench_shards joins the shards' reports. Trace capture and tensor
  /// dumps need the whole benchmark in one process (shard_count 1).
  int shard_index = 0, shard_count = 1;
  int host_rank = 0;  ///< this process's rank on its host: the CUDA device (make_motion_backend)
};

struct ProblemRecord {
  std::string run, set;
  int index = 0;
  bool skipped = false;
  bool planned = false;          ///< the planner's own checks passed
  bool success = false;          ///< validator, with the grasp-target rule
  bool success_no_rule = false;  ///< validator, every obstacle
  std::string reason, reason_no_rule;
  int attempts = 0, ik_seeds = 0, to_seeds = 0;
  double planning_ms = 0, ik_ms = 0, geometric_ms = 0, trajopt_ms = 0;
  double path_length = 0, motion_time = 0, position_error = 0, rotation_error = 0;
  std::string seed_kind;
  IkDiagnosis ik;  ///< IK's candidates over all attempts (motion_planner.h)
};

struct BenchSummary {
  std::string run, set;  ///< set "all" for the overall row
  int problems = 0, skipped = 0, success = 0, success_no_rule = 0;
  double time_median = 0, time_p75 = 0, time_p98 = 0, time_mean = 0;
  double attempts_median = 0, attempts_p75 = 0, attempts_mean = 0;
  double path_length_mean = 0, motion_time_mean = 0;
};

struct BenchReport {
  std::string backend, device;
  std::vector<ProblemRecord> records;
  std::vector<BenchSummary> summaries;
  std::vector<std::pair<std::string, double>> warm_up_ms;  ///< per run and environment
  std::vector<std::pair<std::string, Profile>> profiles;   ///< per run: phases and kernels summed
  int not_run = 0;                                         ///< problems left out by the time limit
  std::vector<std::string> envs;                           ///< the environments run, in order
  /// Per record, its position in the benchmark's order (run, environment, problem), by which
  /// merge_bench_shards interleaves the shards.
  std::vector<size_t> positions;
  int ranks = 1;  ///< processes whose shards this report joins
};

BenchReport run_plan_bench(const BenchOptions& options);

/// One report from the reports of every shard (BenchOptions::shard_*; any order), as one
/// process planning everything would have made it: records in the benchmark's order, kernel
/// calls and phase times summed per run, summaries recomputed, each warm-up from the first
/// shard that ran one. Throws vapr::Error when the shards do not fit together.
BenchReport merge_bench_shards(std::vector<BenchReport> shards, const BenchOptions& options);
/// A shard's report as text for another process, and back, exactly (every double by its bits).
std::string encode_bench_shard(const BenchReport& report);
BenchReport decode_bench_shard(const std::string& text);

// The pieces of run_plan_bench that other drivers (the format search) share with it, so that
// they plan, select and judge exactly as the benchmark does.

/// The environments to run: `envs` (every set of `problems`, in file order, when empty);
/// throws ConfigError naming `dataset` and the unknown environment.
std::vector<std::string> select_environments(const std::vector<MbmProblem>& problems,
                                             const std::filesystem::path& dataset,
                                             const std::vector<std::string>& envs);
/// The first `count` problems of environment `env` (all when count <= 0), marked ones included.
std::vector<const MbmProblem*> environment_problems(const std::vector<MbmProblem>& problems, const std::string& env,
                                                    int count);
/// Plans one problem and judges a planned trajectory with the validator, with and without the
/// grasp-target rule (validator sphere buffer `sphere_buffer`, the planner's tolerances and
/// grasp rule): the record plan-bench keeps for it, `run` left empty. With `skip_marked`, a
/// problem marked by a negative collision_buffer_ik is not planned (record marked skipped).
/// `result`, when given, receives the plan.
ProblemRecord plan_and_validate(MotionPlanner& planner, const Validator& validator, const MbmProblem& problem,
                                double sphere_buffer, PlanResult* result = nullptr, bool skip_marked = false);
/// Markdown tables of a report (what the command prints).
std::string bench_markdown(const BenchReport& report, const BenchOptions& options);
void write_bench_outputs(const BenchReport& report, const BenchOptions& options);
/// The storage token of a run in trace file names and the traces' source.storage: fp32, fp16,
/// fp8 (native E4M3), fp8-e5m2, or fake-<name> for fake quantisation.
std::string storage_token(const BenchRun& run);
/// Nearest-rank percentile (0..100) of values; 0 for none.
double percentile(std::vector<double> values, double pct);

}  // namespace vapr::planner::motion
