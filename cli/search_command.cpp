// `vapr search`: the narrowest storage format per tensor that keeps the planner's success rate
// (vapr/planner/search/format_search.h): FP32 baseline, binary search over widths per tensor, then
// NSGA-II across tensors; prints the tables, writes md/json/csv/gnuplot reports and the best
// configuration per environment as vapr.precision/1 YAML, resumable through a state file.
#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.h"
#include "cli/model_options.h"
#include "cli/options.h"
#include "vapr/parallel/communicator.h"
#include "vapr/parallel/same_inputs.h"
#include "vapr/planner/robot.h"
#include "vapr/planner/search/distributed_evaluator.h"
#include "vapr/planner/search/format_search.h"
#include "vapr/planner/search/trade_report.h"
#include "vapr/gpu_model/converter_timing.h"
#include "vapr/gpu_model/device_profile.h"
#include "vapr/core/data_dir.h"
#include "vapr/core/error.h"
#include "vapr/core/number.h"
#include "vapr/core/provenance.h"

namespace vapr::cli {
namespace {

using planner::search::SearchOptions;

// Numeric options are read as text so that a bad value (NaN, "abc", 1.5 for a count, a count
// past 32 bits) is a ConfigError naming the option (vapr/core/number.h).
constexpr int64_t kMaxCount = 10'000'000;

struct SearchArgs {
  std::string dataset, state, out, config_out, backend = "cpu", seeds = "default";
  std::vector<std::string> envs;
  std::string confirm_problems = "0";
  std::string problems = "20", evals = "200", population = "20", seed = "1", workers, time_limit = "0";
  std::string ik_seeds = "0", to_seeds = "0", ik_iterations, to_iterations, attempts, planner_seed = "1",
              sphere_buffer = "0";
  std::string checks = "quantized", max_extra_work = "0.02", work_weights;
  bool scan = false, quiet = false, no_geometric = false, no_blocks = false;
};

// What every rank's evaluations depend on; the ranks compare it before any work.
parallel::Inputs search_inputs(const SearchOptions& o) {
  nlohmann::json settings = planner::search::search_settings(o);
  const std::string dataset = settings.at("dataset_hash").get<std::string>();
  const std::string weights = settings.at("work_weights").get<std::string>();
  settings.erase("dataset_hash");  // compared on their own, so that a difference is named once
  settings.erase("work_weights");
  return {{"binary", parallel::executable_hash()},
          {"command line", command_line()},
          {"dataset " + o.dataset.string(), dataset},
          {"robot data", parallel::folder_hash(vapr::data_dir() / "robots" / "franka")},
          {"work weights", weights},
          {"settings", fmt::format("fnv1a64:{:016x}", fnv1a64(settings.dump()))}};
}

// The search over MPI ranks: rank 0 searches and keeps the state file, the others plan what it
// sends (vapr/planner/search/distributed_evaluator.h). Rank 0 stops the others however it ends, so
// none is left waiting; they exit with its status, and it alone prints the error.
planner::search::SearchReport search_on_ranks(const SearchOptions& o, parallel::Communicator& ranks) {
  parallel::require_same_inputs(ranks, [&] { return search_inputs(o); });
  if (ranks.rank() != 0) {
    const int code = planner::search::serve_search(o, ranks);
    if (code != 0) throw CLI::RuntimeError(code);  // quietly: rank 0 has said why
    return {};
  }
  try {
    planner::search::SearchReport report = planner::search::run_search(o, &ranks);
    planner::search::stop_evaluation_ranks(ranks, 0, "the search is done");
    return report;
  } catch (const vapr::Error& e) {
    planner::search::stop_evaluation_ranks(ranks, 2, e.what());  // main()'s status for vapr::Error
    throw;
  } catch (const std::exception& e) {
    planner::search::stop_evaluation_ranks(ranks, 3, e.what());
    throw;
  }
}

}  // namespace

void add_search_command(CLI::App& app) {
  auto a = std::make_shared<SearchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "search", "Narrowest format per tensor that keeps the planner's success rate (binary search, then NSGA-II)");
  cmd->add_option("--env", a->envs, "environments (MotionBenchMaker sets) to search; default all")->type_name("ENV");
  cmd->add_option("--dataset", a->dataset, "MotionBenchMaker problem file (default: data/mbm/mb_set.json)")
      ->type_name("FILE");
  cmd->add_option("--problems", a->problems, "first N problems per environment (default 20)")->type_name("N");
  cmd->add_option("--confirm-problems", a->confirm_problems,
                  "multi-fidelity rule: plan the FP32 baseline and the screening front again on the first N problems "
                  "(more than --problems) and choose the answer there (default 0: off)")
      ->type_name("N");
  cmd->add_option("--evals", a->evals, "NSGA-II fitness evaluations per environment (default 200)")->type_name("N");
  cmd->add_option("--population", a->population, "NSGA-II population, a multiple of 4 >= 8 (default 20)")
      ->type_name("N");
  cmd->add_option("--seed", a->seed, "NSGA-II seed (default 1)")->type_name("S");
  cmd->add_option("--backend", a->backend, "cpu | cuda")->check(CLI::IsMember({"cpu", "cuda"}));
  cmd->add_option("--workers", a->workers,
                  "concurrent evaluation workers, each with its own backend (default 1 on "
                  "cpu, 8 on cuda)")
      ->type_name("K");
  cmd->add_option("--state", a->state, "state file of every finished evaluation (default OUT/search_state.json)")
      ->type_name("FILE");
  cmd->add_option("--out", a->out, "folder of the reports (ENV.md .json .csv _pareto.*, search.md)")->type_name("DIR");
  cmd->add_option("--config-out", a->config_out, "folder of the best configurations ENV.yaml (default --out)")
      ->type_name("DIR");
  cmd->add_option("--time-limit", a->time_limit, "seconds; start no evaluation after this, state saved (0: none)")
      ->type_name("SECONDS");
  cmd->add_option("--seeds", a->seeds, "plan-bench seed setting: default | large");
  cmd->add_option("--ik-seeds", a->ik_seeds, "override the seed setting's IK seeds")->type_name("N");
  cmd->add_option("--to-seeds", a->to_seeds, "override the seed setting's TO seeds")->type_name("N");
  cmd->add_option("--ik-iterations", a->ik_iterations, "L-BFGS iterations of IK")->type_name("N");
  cmd->add_option("--to-iterations", a->to_iterations, "L-BFGS iterations of trajectory optimisation")->type_name("N");
  cmd->add_option("--attempts", a->attempts, "planner attempts with fresh seeds")->type_name("N");
  cmd->add_option("--planner-seed", a->planner_seed, "random key of the planner's seeds (default 1)")->type_name("S");
  cmd->add_option("--sphere-buffer", a->sphere_buffer, "sphere buffer of the validator and the checks (m)")
      ->type_name("M");
  cmd->add_option("--checks", a->checks,
                  "planner feasibility checks: quantized (default: the configuration applies to every read) or fp32")
      ->check(CLI::IsMember({"quantized", "fp32"}));
  cmd->add_option("--max-extra-work", a->max_extra_work,
                  "work constraint: at most this fraction more planner work than FP32 (kernel calls weighted by a "
                  "GPU's FP32 time per call; default 0.02; -1: none)")
      ->type_name("F");
  cmd->add_option("--work-weights", a->work_weights,
                  "folder of FP32 traces <env>_<seeds>_fp32.trace.json[.gz] that weigh the calls (default traces/h100)")
      ->type_name("DIR");
  cmd->add_flag("--scan-widths", a->scan, "phase 1 probes every width instead of a binary search");
  cmd->add_flag("--no-block-candidates", a->no_blocks,
                "phase 1 leaves out the block formats (mxfp8e4m3 ... nvfp4), 30 evaluations per environment");
  cmd->add_flag("--no-geometric", a->no_geometric, "no graph seeding");
  cmd->add_flag("--quiet", a->quiet, "no progress lines on stderr");
  cmd->callback([a] {
    SearchOptions o;
    o.dataset = a->dataset.empty() ? vapr::data_dir() / "mbm" / "mb_set.json" : std::filesystem::path(a->dataset);
    o.envs = a->envs;
    o.problems = parse_int("--problems", a->problems, 1, kMaxCount);
    o.confirm_problems = parse_int("--confirm-problems", a->confirm_problems, 0, kMaxCount);
    o.nsga.evaluations = parse_int("--evals", a->evals, 1, kMaxCount);
    o.nsga.population = parse_int("--population", a->population, 1, 100000);
    o.nsga.seed = static_cast<unsigned>(parse_whole("--seed", a->seed, 0, UINT32_MAX));
    o.evaluator.backend = a->backend;
    o.evaluator.workers =
        a->workers.empty() ? (a->backend == "cuda" ? 8 : 1) : parse_int("--workers", a->workers, 1, 256);
    o.time_limit_s = parse_finite("--time-limit", a->time_limit, 0, 1e9);
    o.seeds = a->seeds;
    using namespace planner_limits;
    o.ik_seeds_override = parse_int("--ik-seeds", a->ik_seeds, 0, kIkSeeds);
    o.to_seeds_override = parse_int("--to-seeds", a->to_seeds, 0, kToSeeds);
    if (!a->ik_iterations.empty())
      o.evaluator.planner.ik_iterations = parse_int("--ik-iterations", a->ik_iterations, 1, kIterations);
    if (!a->to_iterations.empty())
      o.evaluator.planner.to_iterations = parse_int("--to-iterations", a->to_iterations, 1, kIterations);
    if (!a->attempts.empty()) o.evaluator.planner.max_attempts = parse_int("--attempts", a->attempts, 1, kAttempts);
    o.evaluator.planner.seed = static_cast<uint64_t>(parse_whole("--planner-seed", a->planner_seed, 0, INT64_MAX));
    o.evaluator.sphere_buffer = parse_finite("--sphere-buffer", a->sphere_buffer, -kSphereBufferM, kSphereBufferM);
    o.evaluator.planner.geometric = !a->no_geometric;
    o.evaluator.planner.check_precision = a->checks == "quantized";
    o.max_extra_work = parse_finite("--max-extra-work", a->max_extra_work, -1, 100);
    o.work_weights_dir = a->work_weights;  // empty: the library's default, traces/h100 beside data/
    o.scan_widths = a->scan;
    o.block_candidates = !a->no_blocks;
    o.progress = !a->quiet;
    o.out_dir = a->out;
    o.config_dir = a->config_out;
    o.state = !a->state.empty()
                  ? std::filesystem::path(a->state)
                  : (a->out.empty() ? std::filesystem::path() : std::filesystem::path(a->out) / "search_state.json");
    // Started by mpirun with several ranks: rank 0 searches, every rank plans (one process: as ever).
    parallel::Communicator& ranks = parallel::world();
    const planner::search::SearchReport report =
        ranks.distributed() ? search_on_ranks(o, ranks) : planner::search::run_search(o);
    if (ranks.rank() != 0) return;  // only rank 0 writes and prints
    planner::search::write_search_outputs(report, o);
    std::fputs(planner::search::search_markdown(report, o).c_str(), stdout);
    if (!report.complete())
      std::cerr << fmt::format(
          "vapr search: stopped by --time-limit; {} holds every finished evaluation, rerun the "
          "same command to continue\n",
          o.state.empty() ? std::string("nothing (no --state)") : o.state.string());
  });
}
VAPR_REGISTER_COMMAND(140, add_search_command);

void add_trade_command(CLI::App& app) {
  struct TradeArgs {
    std::string search_dir, traces, converter, out;
    std::vector<std::string> devices;
    ModelTermArgs model_terms;
  };
  auto a = std::make_shared<TradeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "trade",
      "The search's answers and Pareto fronts as a trade: bits, traffic, success, planner work and the "
      "predicted speedup on every device (trade.md/.csv/.json and a plot)");
  cmd->add_option("search_dir", a->search_dir,
                  "folder of a search's results (ENV.json, e.g. reports/search/h100_quantized)")
      ->required();
  cmd->add_option("--traces", a->traces, "FP32 traces <env>_<seeds>_fp32.trace.json[.gz] (default: traces/h100)");
  cmd->add_option("--device", a->devices, "device profiles: shipped names or YAML files (default: all shipped)");
  cmd->add_option("--converter", a->converter,
                  "converter timing (default: reports/sim/converter_timing_catalog_h100_sxm5_80gb.json)");
  add_path_option(cmd, "--out", &a->out, "output folder (default: build/reports/trade/)");
  add_model_term_options(cmd, &a->model_terms);
  cmd->callback([a] {
    const std::filesystem::path root = repo_root();
    gpu_model::ModelOptions options;
    const std::string launch_fit = apply_model_term_options(a->model_terms, root, &options);
    std::vector<gpu_model::DeviceProfile> devices;
    for (const std::string& d : a->devices.empty() ? gpu_model::shipped_device_names() : a->devices)
      devices.push_back(gpu_model::find_device_profile(d));
    planner::search::TradeReport report = planner::search::build_trade_report(
        a->search_dir, a->traces.empty() ? root / "traces" / "h100" : std::filesystem::path(a->traces), devices,
        a->converter.empty() ? gpu_model::committed_converter_timing(root / "reports")
                             : std::filesystem::path(a->converter),
        options);
    if (!launch_fit.empty()) report.model += fmt::format(" (`{}`)", path_for_report(launch_fit, root));
    if (a->traces.empty()) report.trace_dir = "traces/h100";  // named as the repository has it
    if (a->converter.empty()) report.converter_timing = "reports/sim/converter_timing_catalog_h100_sxm5_80gb.json";
    const std::filesystem::path out = a->out.empty() ? default_output_dir("trade") : std::filesystem::path(a->out);
    std::string command = "vapr trade " + a->search_dir;
    if (!a->out.empty()) command += " --out " + a->out;
    planner::search::write_trade_report(report, out, command);
    fmt::print("{} rows ({} environments' answers and fronts) on {} devices: wrote {}/trade.{{md,csv,json}}\n",
               report.rows.size(),
               std::count_if(report.rows.begin(), report.rows.end(), [](const auto& r) { return r.role == "answer"; }),
               report.devices.size(), out.string());
    for (const std::string& n : report.notes) fmt::print(stderr, "vapr trade: note: {}\n", n);
  });
}
VAPR_REGISTER_COMMAND(150, add_trade_command);

}  // namespace vapr::cli
