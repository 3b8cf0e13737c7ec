// The per-environment format search and its reports (format_search.h).
#include "vapr/planner/search/format_search.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <sstream>

#include "vapr/parallel/communicator.h"
#include "vapr/planner/motion/plan_bench.h"
#include "vapr/planner/search/distributed_evaluator.h"
#include "vapr/core/atomic_file.h"
#include "vapr/core/data_dir.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/plot.h"
#include "vapr/core/provenance.h"
#include "vapr/generated/planner_hash.h"
#include "vapr/gpu_model/converter_timing.h"
#include "vapr/gpu_model/launch_fit.h"
#include "vapr/gpu_model/simulation.h"
#include "vapr/gpu_model/traffic_model.h"

namespace vapr::planner::search {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double rate(const Evaluation& e) { return e.problems ? static_cast<double>(e.successes) / e.problems : 0.0; }

std::string tensor_label(size_t t) { return std::string(core::kTensorNames[t]); }

// " on each of N MPI ranks" after a worker count, nothing for one process.
std::string ranks_note(int ranks) { return ranks > 1 ? fmt::format(" on each of {} MPI ranks", ranks) : std::string(); }

/// Fewest bits, then least traffic, then most successes, then catalog order.
bool better_answer(const std::pair<Genome, Evaluation>& a, const std::pair<Genome, Evaluation>& b,
                   const TensorTraffic& traffic) {
  if (total_bits(a.first) != total_bits(b.first)) return total_bits(a.first) < total_bits(b.first);
  const double ta = traffic_bytes(a.first, traffic), tb = traffic_bytes(b.first, traffic);
  if (ta != tb) return ta < tb;
  if (a.second.successes != b.second.successes) return a.second.successes > b.second.successes;
  return a.first < b.first;
}

std::string genome_formats(const Genome& g) {
  std::vector<std::string> parts;
  for (size_t t = 0; t < g.size(); ++t) parts.push_back(tensor_label(t) + " " + format_label(g[t]));
  return fmt::format("{}", fmt::join(parts, ", "));
}

json evaluation_json(const Genome& g, const Evaluation& e, const Evaluation& baseline, const TensorTraffic& traffic) {
  json j;
  j["config"] = genome_key(g);
  for (size_t t = 0; t < g.size(); ++t) j["formats"][tensor_label(t)] = format_label(g[t]);
  j["bits"] = total_bits(g);
  j["successes"] = e.successes;
  j["problems"] = e.problems;
  j["success_rate"] = rate(e);
  j["drop"] = success_drop(e, baseline);
  j["traffic_reduction"] = traffic_reduction(g, traffic);
  j["seconds"] = e.seconds;
  j["work_us"] = e.work_us;
  j["work_ratio"] = baseline.work_us > 0 ? json(e.work_us / baseline.work_us) : json();
  return j;
}

}  // namespace

bool SearchReport::complete() const {
  for (const EnvSearch& e : envs)
    if (!e.complete) return false;
  return true;
}

int success_drop(const Evaluation& e, const Evaluation& baseline) {
  return std::max(0, baseline.successes - e.successes);
}

void check_search_options(const SearchOptions& o) {
  if (o.problems < 1) throw ConfigError(fmt::format("--problems {}: at least 1 is needed", o.problems));
  if (o.confirm_problems != 0 && o.confirm_problems <= o.problems)
    throw ConfigError(fmt::format("--confirm-problems {}: must be more than --problems {} (or 0: no confirmation)",
                                  o.confirm_problems, o.problems));
  if (o.evaluator.workers < 1)
    throw ConfigError(fmt::format("--workers {}: at least 1 is needed", o.evaluator.workers));
  if (!std::isfinite(o.time_limit_s) || o.time_limit_s < 0)
    throw ConfigError(fmt::format("--time-limit {}: expected a number of seconds >= 0", o.time_limit_s));
  if (!std::isfinite(o.evaluator.sphere_buffer))
    throw ConfigError(fmt::format("--sphere-buffer {}: expected a finite number of metres", o.evaluator.sphere_buffer));
  if (o.nsga.evaluations < 1) throw ConfigError(fmt::format("--evals {}: at least 1 is needed", o.nsga.evaluations));
  check_nsga_options(o.nsga);
  if (o.seeds != "default" && o.seeds != "large")
    throw ConfigError("--seeds " + o.seeds + ": expected default or large");
}

namespace {
// SearchOptions::work_weights_dir, or the repository's traces/h100 (beside data/).
std::filesystem::path weights_dir(const SearchOptions& o) {
  return o.work_weights_dir.empty() ? vapr::data_dir().parent_path() / "traces" / "h100" : o.work_weights_dir;
}

// What the work weights are: every FP32 trace of the seed setting in the folder, by content.
std::string work_weights_hash(const SearchOptions& o) {
  if (o.max_extra_work < 0) return "none";
  const std::filesystem::path dir = weights_dir(o);
  if (!std::filesystem::is_directory(dir))
    throw ConfigError(fmt::format("--work-weights {}: not a folder of FP32 traces", dir.string()));
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name.find("_" + o.seeds + "_fp32.trace.json") != std::string::npos) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::string all;
  for (const auto& f : files) all += f.filename().string() + "=" + content_hash(f) + ";";
  return fmt::format("fnv1a64:{:016x}", fnv1a64(all));
}
}  // namespace

json search_settings(const SearchOptions& o) {
  const motion::PlannerOptions& p = o.evaluator.planner;
  return {{"dataset", o.dataset.filename().string()},
          {"dataset_hash", content_hash(o.dataset)},
          // The planner, format library and robot sources (planner/search/CMakeLists.txt): a
          // state made by other planner code is refused rather than served from its cache.
          {"planner_sources", vapr::generated::kPlannerHash},
          {"problems", o.problems},
          {"backend", o.evaluator.backend},
          {"sphere_buffer", o.evaluator.sphere_buffer},
          {"seeds", o.seeds},
          {"ik_seeds_override", o.ik_seeds_override},
          {"to_seeds_override", o.to_seeds_override},
          {"planner_seed", p.seed},
          {"ik_iterations", p.ik_iterations},
          {"to_iterations", p.to_iterations},
          {"max_attempts", p.max_attempts},
          {"horizon", p.horizon},
          {"geometric", p.geometric},
          {"graph_samples", p.graph_samples},
          {"grasp_rule", p.grasp_rule},
          {"checks", p.check_precision ? "quantized" : "fp32"},
          {"max_extra_work", o.max_extra_work},
          {"work_weights", work_weights_hash(o)}};
}

EnvSearch search_environment(CachedEvaluator& ev, const NsgaOptions& nsga, bool scan_widths,
                             const TensorTraffic& traffic, double max_extra_work, bool block_candidates) {
  const auto t0 = Clock::now();
  EnvSearch out;
  out.env = ev.env();
  out.traffic = traffic;
  auto finish = [&] {
    out.new_evaluations = ev.new_evaluations();
    out.cached_evaluations = ev.cached_evaluations();
    out.evaluation_s = ev.evaluation_seconds();
    out.wall_s = seconds_since(t0);
    out.evaluations.assign(ev.seen().begin(), ev.seen().end());
  };
  try {
    // Baseline, phase 1, the sanity check and NSGA-II's fitness evaluations (repeats served once).
    ev.expect_at_most(2 + width_search_evaluations_at_most(scan_widths, block_candidates) + nsga.evaluations);
    ev.note("baseline: FP32");
    out.baseline = ev.evaluate(fp32_genome());
    out.requirement = Requirement{out.baseline.successes, max_extra_work < 0 ? 0.0 : out.baseline.work_us,
                                  std::max(0.0, max_extra_work)};
    ev.note(fmt::format("phase 1: {} over widths per tensor, baseline {}/{}", scan_widths ? "scan" : "binary search",
                        out.baseline.successes, out.baseline.problems));
    out.phase1 = search_widths(ev, out.requirement, scan_widths, block_candidates);
    std::vector<std::string> widths;
    for (const TensorWidth& tw : out.phase1.tensors)
      widths.push_back(fmt::format("{} {}", core::tensor_name(tw.tensor), format_label(tw.format)));
    ev.note(fmt::format("phase 1 done: {}", fmt::join(widths, ", ")));
    out.sanity = ev.evaluate(single_tensor_genome(core::Tensor::kOutSpheres, find_format("E2M1")));
    ev.note(fmt::format("sanity: E2M1 out_spheres {}/{} (drop {})", out.sanity.successes, out.sanity.problems,
                        success_drop(out.sanity, out.baseline)));
    std::array<int, core::kTensorCount> min_width{};
    Genome combined{};
    for (size_t t = 0; t < core::kTensorCount; ++t) {
      min_width[t] = out.phase1.tensors[t].width;
      combined[t] = out.phase1.tensors[t].format;
    }
    ev.note(fmt::format("phase 2: NSGA-II, population {}, {} fitness evaluations, seed {}", nsga.population,
                        nsga.evaluations, nsga.seed));
    out.phase2 = run_nsga(ev, out.requirement, min_width, nsga, {combined});
  } catch (const SearchStopped& stopped) {
    out.stopped = stopped.what();
    finish();
    return out;
  }
  finish();
  out.complete = true;

  // The answer: fewest bits with no drop and within the work constraint, over everything
  // evaluated (FP32 qualifies).
  std::pair<Genome, Evaluation> best{fp32_genome(), out.baseline};
  // Block formats are phase-1 candidates (width_search.h), reported there; answers and the front
  // are of catalog formats, the genes NSGA-II searches.
  for (const auto& entry : out.evaluations)
    if (!has_block_format(entry.first) && out.requirement.kept(entry.second) && better_answer(entry, best, traffic))
      best = entry;
  out.best = best.first;
  out.best_evaluation = best.second;

  // Pareto front of (bits, drop) within the work constraint: fewest bits first, each with a
  // smaller drop than every narrower one.
  std::vector<std::pair<Genome, Evaluation>> sorted;
  for (const auto& entry : out.evaluations)
    if (!has_block_format(entry.first) && out.requirement.work_ok(entry.second)) sorted.push_back(entry);
  std::sort(sorted.begin(), sorted.end(), [&](const auto& a, const auto& b) {
    const int da = success_drop(a.second, out.baseline), db = success_drop(b.second, out.baseline);
    if (total_bits(a.first) != total_bits(b.first)) return total_bits(a.first) < total_bits(b.first);
    if (da != db) return da < db;
    return better_answer(a, b, traffic);
  });
  int best_drop = std::numeric_limits<int>::max();
  for (const auto& entry : sorted) {
    const int d = success_drop(entry.second, out.baseline);
    if (d < best_drop) {
      out.pareto.push_back(entry);
      best_drop = d;
    }
  }
  return out;
}

void confirm_front(EnvSearch& e, CachedEvaluator& confirm, double max_extra_work) {
  if (!e.complete) return;
  std::vector<Genome> batch{fp32_genome()};
  for (const auto& entry : e.pareto) batch.push_back(entry.first);
  confirm.note(fmt::format("confirming the baseline and {} front configuration(s) on {} problems", e.pareto.size(),
                           confirm.problems()));
  confirm.expect_at_most(static_cast<int>(batch.size()));
  const std::vector<Evaluation> results = confirm.evaluate(batch);
  e.confirm_baseline = results[0];
  e.confirm_requirement =
      Requirement{e.confirm_baseline.successes, max_extra_work < 0 ? 0.0 : e.confirm_baseline.work_us,
                  std::max(0.0, max_extra_work)};
  e.screen_best = e.best;
  e.screen_best_evaluation = e.best_evaluation;
  std::pair<Genome, Evaluation> best{fp32_genome(), e.confirm_baseline};
  for (size_t i = 0; i < e.pareto.size(); ++i) {
    e.confirmed.emplace_back(e.pareto[i].first, results[i + 1]);
    if (e.confirm_requirement.kept(results[i + 1]) && better_answer(e.confirmed.back(), best, e.traffic))
      best = e.confirmed.back();
  }
  e.best = best.first;
  e.best_evaluation = best.second;
}

std::string fidelity_key(const std::string& env, int problems) { return fmt::format("{}@{}", env, problems); }

std::pair<std::string, int> parse_fidelity_key(const std::string& key) {
  const size_t at = key.rfind('@');
  if (at == std::string::npos) return {key, 0};
  const std::string count = key.substr(at + 1);
  if (count.empty() || count.find_first_not_of("0123456789") != std::string::npos || count.size() > 9)
    throw ConfigError(fmt::format("environment key '{}': expected ENV@PROBLEMS", key));
  return {key.substr(0, at), std::stoi(count)};
}

namespace {
// The FP32 trace that weighs an environment's kernel calls (SearchOptions::work_weights_dir).
std::filesystem::path work_weights_file(const SearchOptions& o, const std::string& env) {
  const std::filesystem::path dir = weights_dir(o);
  for (const char* suffix : {".trace.json", ".trace.json.gz"}) {
    const std::filesystem::path f = dir / (env + "_" + o.seeds + "_fp32" + suffix);
    if (std::filesystem::exists(f)) return f;
  }
  throw ConfigError(
      fmt::format("work constraint: no FP32 trace {}_{}_fp32.trace.json[.gz] in {} to weigh the "
                  "planner's kernel calls; pass --work-weights DIR, or --max-extra-work -1 for none",
                  env, o.seeds, dir.string()));
}
}  // namespace

double predicted_speedup(const Genome& genome, const std::filesystem::path& fp32_trace, std::string* on) {
  const gpu_model::SimulationTrace t = gpu_model::load_simulation_trace(fp32_trace);
  const core::PrecisionConfig config = genome_config(genome, genome_key(genome));
  gpu_model::ModelOptions options;
  const std::filesystem::path root = vapr::data_dir().parent_path();
  const std::filesystem::path table = gpu_model::committed_converter_timing(root / "reports");
  if (std::filesystem::exists(table)) options.converter = gpu_model::load_converter_timing(table).cost_for(config);
  // The same fixed time per call as `vapr simulate` by default: the committed launch fit.
  const std::filesystem::path fit = gpu_model::committed_launch_fit(root);
  const bool fitted = std::filesystem::exists(fit);
  if (fitted) options.fixed_us_by_kernel = gpu_model::read_launch_fit(fit);
  const gpu_model::TrafficModel model(t.measured_on, t.measured_on, options);
  if (on)
    *on = fmt::format("{} ({}; {})", t.measured_on.name, fp32_trace.filename().string(),
                      fitted ? "launch fit reports/validation/launch/fit.json" : "constant launch time");
  return model.predict(t.trace, config).speedup();
}

namespace {
// The evaluator options of one environment: the seed setting and its overrides, the work
// weights; the same on every rank (serve_search builds its evaluators with it too).
PlannerEvaluatorOptions environment_options(const SearchOptions& o, const std::string& env, int host_rank) {
  PlannerEvaluatorOptions eo = o.evaluator;
  motion::apply_seed_setting(o.seeds, env, &eo.planner);
  if (o.ik_seeds_override > 0) eo.planner.ik_seeds = o.ik_seeds_override;
  if (o.to_seeds_override > 0) eo.planner.to_seeds = o.to_seeds_override;
  if (o.max_extra_work >= 0)
    eo.work_weights = std::make_shared<const WorkWeights>(WorkWeights::from_trace_file(work_weights_file(o, env)));
  eo.host_rank = host_rank;
  return eo;
}
}  // namespace

int serve_search(const SearchOptions& o, parallel::Communicator& comm, std::string* reason) {
  // What run_search loads, loaded again here; an error becomes the answer to rank 0's first
  // work (serve_evaluations), so rank 0 reports it and stops every rank.
  std::vector<MbmProblem> all;
  std::unique_ptr<Robot> robot;
  std::unique_ptr<motion::Validator> validator;
  std::string current;
  std::unique_ptr<PlannerEvaluator> evaluator;
  auto evaluator_for = [&](const std::string& env) -> PlannerEvaluator& {
    if (!robot) {
      check_search_options(o);
      all = load_mbm(o.dataset);
      robot = std::make_unique<Robot>(load_default_robot());
      validator = std::make_unique<motion::Validator>(*robot, vapr::data_dir() / "robots" / "franka" / "spheres.yaml");
    }
    if (!evaluator || env != current) {
      evaluator.reset();
      // "env" at the screening problem count, "env@N" at a confirmation's (confirm_front).
      const auto [name, problems] = parse_fidelity_key(env);
      motion::select_environments(all, o.dataset, {name});  // an unknown one is an error, as on rank 0
      evaluator = std::make_unique<PlannerEvaluator>(
          *robot, *validator, motion::environment_problems(all, name, problems > 0 ? problems : o.problems),
          environment_options(o, name, comm.host_rank()));
      current = env;
    }
    return *evaluator;
  };
  return serve_evaluations(comm, evaluator_for, reason);
}

SearchReport run_search(const SearchOptions& o, parallel::Communicator* ranks) {
  check_search_options(o);
  const bool distributed = ranks != nullptr && ranks->distributed();
  const auto t0 = Clock::now();
  const std::vector<MbmProblem> all = load_mbm(o.dataset);
  const std::vector<std::string> envs = motion::select_environments(all, o.dataset, o.envs);
  const Robot robot = load_default_robot();
  const motion::Validator validator(robot, vapr::data_dir() / "robots" / "franka" / "spheres.yaml");
  EvaluationCache cache(o.state, search_settings(o));
  auto stop = [&] { return o.time_limit_s > 0 && seconds_since(t0) > o.time_limit_s; };
  auto progress = [&](const std::string& line) {
    if (o.progress) std::cerr << line << "\n";
  };

  SearchReport report;
  report.backend = o.evaluator.backend;
  report.workers = o.evaluator.workers;
  report.ranks = distributed ? ranks->size() : 1;
  // Every environment is attempted even after the time limit: each runs on from the state file
  // and stops at its first evaluation that is not there.
  for (const std::string& env : envs) {
    const PlannerEvaluatorOptions eo = environment_options(o, env, distributed ? ranks->host_rank() : 0);
    PlannerEvaluator planner_evaluator(robot, validator, motion::environment_problems(all, env, o.problems), eo);
    report.device = planner_evaluator.device();
    progress(fmt::format("[{}] {} problems, {} IK / {} TO seeds, {} on {} with {} worker(s){}; {} evaluations cached",
                         env, planner_evaluator.problems(), eo.planner.ik_seeds, eo.planner.to_seeds,
                         o.evaluator.backend, report.device, eo.workers, ranks_note(report.ranks), cache.size(env)));
    std::optional<DistributedEvaluator> spread;
    if (distributed) spread.emplace(planner_evaluator, *ranks, env);
    CachedEvaluator ev(distributed ? static_cast<ConfigEvaluator&>(*spread) : planner_evaluator, cache, env, stop,
                       progress);
    EnvSearch result = search_environment(ev, o.nsga, o.scan_widths, tensor_traffic(eo.planner, robot.spheres()),
                                          o.max_extra_work, o.block_candidates);
    if (result.complete && o.confirm_problems > 0) {
      PlannerEvaluator confirm_evaluator(robot, validator, motion::environment_problems(all, env, o.confirm_problems),
                                         eo);
      const std::string key = fidelity_key(env, confirm_evaluator.problems());
      std::optional<DistributedEvaluator> confirm_spread;
      if (distributed) confirm_spread.emplace(confirm_evaluator, *ranks, key);
      CachedEvaluator confirm(distributed ? static_cast<ConfigEvaluator&>(*confirm_spread) : confirm_evaluator, cache,
                              key, stop, progress);
      try {
        confirm_front(result, confirm, o.max_extra_work);
      } catch (const SearchStopped& stopped) {
        result.complete = false;
        result.stopped = fmt::format("confirmation on {} problems: {}", confirm.problems(), stopped.what());
      }
      result.new_evaluations += confirm.new_evaluations();
      result.cached_evaluations += confirm.cached_evaluations();
      result.evaluation_s += confirm.evaluation_seconds();
    }
    if (result.complete && o.max_extra_work >= 0)
      result.predicted_speedup = predicted_speedup(result.best, work_weights_file(o, env), &result.predicted_on);
    if (result.new_evaluations > 0)
      cache.add_run(env,
                    RunRecord{result.new_evaluations, result.evaluation_s, report.device, eo.workers, report.ranks});
    result.runs = cache.runs(env);
    progress(result.complete
                 ? fmt::format("[{}] done: best {} ({} bits, {}/{}), {} new + {} cached evaluations, {:.1f} s, "
                               "{:.3f} evaluations/s",
                               env, genome_key(result.best), total_bits(result.best), result.best_evaluation.successes,
                               result.best_evaluation.problems, result.new_evaluations, result.cached_evaluations,
                               result.wall_s,
                               result.evaluation_s > 0 ? result.new_evaluations / result.evaluation_s : 0.0)
                 : fmt::format("[{}] stopped by the time limit ({}); {} evaluations stored in {}; rerun the same "
                               "command to continue",
                               env, result.stopped, cache.size(env),
                               o.state.empty() ? "memory only (no --state)" : o.state.string()));
    report.envs.push_back(std::move(result));
  }
  report.wall_s = seconds_since(t0);
  return report;
}

std::string precision_yaml(const Genome& genome, const std::string& name, const std::string& comment) {
  std::ostringstream y;
  y << "# " << comment << "\n";
  y << "schema: " << core::kPrecisionSchema << "\n";
  y << "name: " << name << "\n";
  y << "tensors:\n";
  for (size_t t = 0; t < genome.size(); ++t)
    y << "  " << tensor_label(t) << ": " << core::format_name(core::kCatalog[static_cast<size_t>(genome[t])].format)
      << "   # " << format_label(genome[t]) << "\n";
  return y.str();
}

std::string environment_markdown(const EnvSearch& e, const SearchReport& report, const SearchOptions& o) {
  std::ostringstream md;
  md << fmt::format("## {}\n\n", e.env);
  if (!e.complete) {
    md << fmt::format("**Incomplete** ({}): {} evaluations stored; rerun the same command to continue.\n\n", e.stopped,
                      e.new_evaluations + e.cached_evaluations);
    return md.str();
  }
  const int n = e.baseline.problems;
  md << fmt::format("Baseline (FP32): {}/{} ({:.1f}%), validator with the grasp-target rule.\n\n", e.baseline.successes,
                    n, 100 * rate(e.baseline));
  const int sanity_drop = success_drop(e.sanity, e.baseline);
  md << fmt::format("Sanity check, E2M1 for out_spheres (the rest FP32): {}/{}, drop {} — {}\n\n", e.sanity.successes,
                    n, sanity_drop,
                    sanity_drop > 0 ? "a drop, as a destructive format must show."
                                    : "**NO DROP: this format should be destructive; check the evaluation.**");
  md << "### Phase 1: narrowest format per tensor (the other four FP32)\n\n";
  md << fmt::format("{} over the widths 4 5 6 8 10 16 32; a width passes when one of its splits keeps {}/{}.\n\n",
                    o.scan_widths ? "Every width probed" : "Binary search", e.baseline.successes, n);
  md << "| tensor | narrowest width | split that passed | successes | probes (width: best split successes) | "
        "non-monotonic widths |\n|---|---|---|---|---|---|\n";
  for (const TensorWidth& tw : e.phase1.tensors) {
    std::vector<std::string> probes;
    int passed_successes = e.baseline.successes;
    for (const WidthProbe& p : tw.probes) {
      probes.push_back(
          fmt::format("{}: {} {}{}", p.width, format_label(p.best_split), p.best_successes, p.passed ? " pass" : ""));
      if (p.width == tw.width) passed_successes = p.best_successes;
    }
    md << fmt::format(
        "| {} | {} | {} | {}/{} | {} | {} |\n", core::tensor_name(tw.tensor), tw.width, format_label(tw.format),
        passed_successes, n, fmt::join(probes, "; "),
        tw.non_monotonic.empty() ? std::string("-") : fmt::format("{}", fmt::join(tw.non_monotonic, " ")));
  }
  if (std::any_of(e.phase1.tensors.begin(), e.phase1.tensors.end(),
                  [](const TensorWidth& tw) { return !tw.blocks.empty(); })) {
    md << "\n#### Block formats per tensor (the other four FP32)\n\n";
    md << "Each block format alone on the tensor, bits per value with its scale; *beats plain*: the block format "
          "with the fewest bits that keeps the successes (and the work constraint) when those bits are fewer than the "
          "narrowest plain width's. Block formats are not NSGA-II genes.\n\n";
    md << "| tensor | narrowest plain | block formats (bits: successes) | beats plain |\n|---|---|---|---|\n";
    for (const TensorWidth& tw : e.phase1.tensors) {
      std::vector<std::string> cells;
      for (const BlockProbe& b : tw.blocks)
        cells.push_back(fmt::format("{} ({:g}): {}/{}{}", format_label(b.format), b.bits, b.evaluation.successes,
                                    b.evaluation.problems, b.passed ? " pass" : ""));
      md << fmt::format("| {} | {} {} bits | {} | {} |\n", core::tensor_name(tw.tensor), format_label(tw.format),
                        tw.width, fmt::join(cells, "; "),
                        tw.block_beats_plain < 0
                            ? std::string("no")
                            : fmt::format("yes: {} at {:g} bits", format_label(tw.block_beats_plain),
                                          format_bits(tw.block_beats_plain)));
    }
  }
  md << "\n### Phase 2: NSGA-II over the cut catalog\n\n";
  std::vector<std::string> sizes;
  for (size_t t = 0; t < e.phase2.allowed.size(); ++t) sizes.push_back(std::to_string(e.phase2.allowed[t].size()));
  md << fmt::format(
      "Space: {:.0f} configurations (21^5), cut to {:.0f} ({}) by the phase-1 widths. Population {}, "
      "{} generations, {} fitness evaluations, seed {}.\n\n",
      e.phase2.space_before, e.phase2.space_after, fmt::join(sizes, " x "), o.nsga.population, e.phase2.generations,
      e.phase2.fitness_evaluations, o.nsga.seed);
  const Requirement& chosen = e.answer_requirement();
  md << fmt::format(
      "**Best (fewest bits, no drop{}{}):** {} — {} bits (FP32: 160), {}/{}, traffic reduction {:.1f}% "
      "(packed, weighted by tensor sizes){}.\n\n",
      chosen.work_us > 0 ? fmt::format(", planner work at most {:.0f}% above FP32's", 100 * chosen.max_extra_work) : "",
      e.confirmed_answer() ? fmt::format(", confirmed on {} problems", e.confirm_baseline.problems) : "",
      genome_formats(e.best), total_bits(e.best), e.best_evaluation.successes, e.best_evaluation.problems,
      100 * traffic_reduction(e.best, e.traffic),
      chosen.work_us > 0 ? fmt::format("; planner work {:.3f} x FP32's (kernel calls at a GPU's FP32 time per call)",
                                       chosen.work_ratio(e.best_evaluation))
                         : "");
  if (e.confirmed_answer()) {
    md << fmt::format(
        "Multi-fidelity rule: the search screened on {} problems; the FP32 baseline ({}/{}) and every "
        "configuration of the screening front below were planned again on {} problems, and the answer is "
        "the fewest bits that keeps the baseline's successes there{}. On the screening problems alone the "
        "answer would have been {} ({} bits, {}/{}).\n\n",
        n, e.confirm_baseline.successes, e.confirm_baseline.problems, e.confirm_baseline.problems,
        e.confirm_requirement.work_us > 0 ? " and the work constraint" : "", genome_key(e.screen_best),
        total_bits(e.screen_best), e.screen_best_evaluation.successes, e.screen_best_evaluation.problems);
    md << fmt::format(
        "| bits | screening ({} problems) | confirmed ({} problems) | drop confirmed | work confirmed (x FP32) "
        "| kept | configuration |\n|---|---|---|---|---|---|---|\n",
        n, e.confirm_baseline.problems);
    for (size_t i = 0; i < e.confirmed.size(); ++i) {
      const auto& [g, ev] = e.confirmed[i];
      md << fmt::format(
          "| {} | {}/{} | {}/{} | {} | {} | {} | {} |\n", total_bits(g), e.pareto[i].second.successes,
          e.pareto[i].second.problems, ev.successes, ev.problems, success_drop(ev, e.confirm_baseline),
          e.confirm_requirement.work_us > 0 ? fmt::format("{:.3f}", e.confirm_requirement.work_ratio(ev)) : "-",
          e.confirm_requirement.kept(ev) ? "yes" : "no", genome_key(g));
    }
    md << "\n";
  }
  if (e.predicted_speedup > 0)
    md << fmt::format(
        "Predicted whole-run speedup of the answer: {:.3f}x on {} (the traffic model, FP32's kernel "
        "sequence at the answer's formats; `vapr simulate --emulated` prices its own sequence).\n\n",
        e.predicted_speedup, e.predicted_on);
  md << "Pareto front (bits, drop) over every configuration evaluated within the work constraint:\n\n| bits | "
        "successes | drop | traffic reduction | work (x FP32) | configuration |\n|---|---|---|---|---|---|\n";
  for (const auto& [g, ev] : e.pareto)
    md << fmt::format("| {} | {}/{} | {} | {:.1f}% | {} | {} |\n", total_bits(g), ev.successes, ev.problems,
                      success_drop(ev, e.baseline), 100 * traffic_reduction(g, e.traffic),
                      e.requirement.work_us > 0 ? fmt::format("{:.3f}", e.requirement.work_ratio(ev)) : "-",
                      genome_key(g));
  md << fmt::format(
      "\nEvaluations: {} configurations, {} new, {} from the state file; this run's wall {:.1f} s ({} on "
      "{}, {} worker(s){}).\n\n",
      e.evaluations.size(), e.new_evaluations, e.cached_evaluations, e.wall_s, report.backend, report.device,
      report.workers, ranks_note(report.ranks));
  if (!e.runs.empty()) {
    md << "Throughput of every run that evaluated (from the state file):\n\n| run | new evaluations | evaluation time "
          "(s) "
          "| evaluations/s | device | workers |\n|---|---|---|---|---|---|\n";
    for (size_t i = 0; i < e.runs.size(); ++i) {
      const RunRecord& r = e.runs[i];
      md << fmt::format("| {} | {} | {:.1f} | {:.3f} | {} | {}{} |\n", i + 1, r.new_evaluations, r.evaluation_s,
                        evaluations_per_second({r}), r.device, r.workers, ranks_note(r.ranks));
    }
    md << fmt::format("\nOver all runs: {:.3f} evaluations/s.\n\n", evaluations_per_second(e.runs));
  }
  return md.str();
}

std::string search_markdown(const SearchReport& report, const SearchOptions& o) {
  std::ostringstream md;
  md << fmt::format("# vapr search: {} ({}, {} worker(s){}), {} problems per environment, dataset {}\n\n",
                    report.device, report.backend, report.workers, ranks_note(report.ranks), o.problems,
                    o.dataset.filename().string());
  md << "| env | baseline | best (out_spheres, grad_out_spheres, out_vec, closest_pt, closest_pt_swept) | bits | "
        "successes | traffic reduction | evaluations (new) | wall (s) | evaluations/s (all runs) "
        "|\n|---|---|---|---|---|---|---|---|---|\n";
  for (const EnvSearch& e : report.envs) {
    if (!e.complete) {
      md << fmt::format("| {} | incomplete | | | | | {} ({}) | {:.1f} | |\n", e.env,
                        e.new_evaluations + e.cached_evaluations, e.new_evaluations, e.wall_s);
      continue;
    }
    md << fmt::format("| {} | {}/{} | {} | {} | {}/{} | {:.1f}% | {} ({}) | {:.1f} | {:.3f} |\n", e.env,
                      e.baseline.successes, e.baseline.problems, genome_key(e.best), total_bits(e.best),
                      e.best_evaluation.successes, e.best_evaluation.problems,
                      100 * traffic_reduction(e.best, e.traffic), e.evaluations.size(), e.new_evaluations, e.wall_s,
                      evaluations_per_second(e.runs));
  }
  md << "\n";
  if (!report.complete()) md << "**Stopped by the time limit: rerun the same command (same --state) to continue.**\n\n";
  for (const EnvSearch& e : report.envs) md << environment_markdown(e, report, o);
  return md.str();
}

void write_search_outputs(const SearchReport& report, const SearchOptions& o) {
  if (o.out_dir.empty()) return;
  const std::filesystem::path config_dir = o.config_dir.empty() ? o.out_dir : o.config_dir;
  const std::string gnuplot = find_gnuplot();  // once for every environment's plot
  for (const EnvSearch& e : report.envs) {
    if (!e.complete) continue;
    const std::string base = (o.out_dir / e.env).string();
    json j;
    j["schema"] = "vapr.search/1";
    j["env"] = e.env;
    j["backend"] = report.backend;
    j["device"] = report.device;
    j["workers"] = report.workers;
    j["ranks"] = report.ranks;
    j["settings"] = search_settings(o);
    j["nsga"] = {{"population", o.nsga.population},
                 {"evaluations", o.nsga.evaluations},
                 {"seed", o.nsga.seed},
                 {"generations", e.phase2.generations},
                 {"fitness_evaluations", e.phase2.fitness_evaluations}};
    j["provenance"] = {{"git", git_revision()}, {"cpu", cpu_description()}, {"time", utc_timestamp()}};
    j["baseline"] = evaluation_json(fp32_genome(), e.baseline, e.baseline, e.traffic);
    j["sanity_e2m1_out_spheres"] = evaluation_json(single_tensor_genome(core::Tensor::kOutSpheres, find_format("E2M1")),
                                                   e.sanity, e.baseline, e.traffic);
    j["sanity_shows_drop"] = success_drop(e.sanity, e.baseline) > 0;
    for (const TensorWidth& tw : e.phase1.tensors) {
      json t{{"tensor", core::tensor_name(tw.tensor)},
             {"width", tw.width},
             {"format", format_label(tw.format)},
             {"non_monotonic_widths", tw.non_monotonic},
             {"probes", json::array()}};
      for (const WidthProbe& p : tw.probes) {
        json pj{{"width", p.width},
                {"passed", p.passed},
                {"best_split", format_label(p.best_split)},
                {"best_successes", p.best_successes},
                {"splits", json::object()}};
        for (const auto& [f, ev] : p.splits) pj["splits"][format_label(f)] = ev.successes;
        t["probes"].push_back(pj);
      }
      if (!tw.blocks.empty()) {
        t["blocks"] = json::array();
        for (const BlockProbe& b : tw.blocks)
          t["blocks"].push_back({{"format", format_label(b.format)},
                                 {"bits", b.bits},
                                 {"successes", b.evaluation.successes},
                                 {"problems", b.evaluation.problems},
                                 {"passed", b.passed}});
        t["block_beats_plain"] = tw.block_beats_plain < 0 ? json(nullptr) : json(format_label(tw.block_beats_plain));
      }
      j["phase1"].push_back(t);
    }
    j["phase2"]["space_before"] = e.phase2.space_before;
    j["phase2"]["space_after"] = e.phase2.space_after;
    for (size_t t = 0; t < e.phase2.allowed.size(); ++t)
      for (int f : e.phase2.allowed[t]) j["phase2"]["allowed"][tensor_label(t)].push_back(format_label(f));
    j["best"] = evaluation_json(e.best, e.best_evaluation, e.baseline, e.traffic);
    if (e.predicted_speedup > 0)
      j["best"]["predicted_speedup"] = {{"speedup", e.predicted_speedup}, {"on", e.predicted_on}};
    if (e.confirmed_answer()) {
      json c = {{"problems", e.confirm_baseline.problems},
                {"baseline", {{"successes", e.confirm_baseline.successes}, {"work_us", e.confirm_baseline.work_us}}},
                {"screen_best", evaluation_json(e.screen_best, e.screen_best_evaluation, e.baseline, e.traffic)},
                {"front", json::array()}};
      for (const auto& [g, ev] : e.confirmed) {
        json f = evaluation_json(g, ev, e.confirm_baseline, e.traffic);
        f["kept"] = e.confirm_requirement.kept(ev);
        c["front"].push_back(f);
      }
      j["confirmation"] = c;
    }
    j["traffic_model"] =
        "packed bytes of the five tensors (floor(32/width) codes per word) per IK and per "
        "trajectory-optimisation iteration at the planner's batch shapes, times the iteration counts";
    for (const auto& [g, ev] : e.pareto) j["pareto"].push_back(evaluation_json(g, ev, e.baseline, e.traffic));
    j["evaluations"] = {{"configurations", e.evaluations.size()},
                        {"new", e.new_evaluations},
                        {"cached", e.cached_evaluations},
                        {"wall_s", e.wall_s},
                        {"evaluation_s", e.evaluation_s},
                        {"evaluations_per_s", e.evaluation_s > 0 ? e.new_evaluations / e.evaluation_s : 0.0},
                        {"evaluations_per_s_all_runs", evaluations_per_second(e.runs)}};
    j["runs"] = json::array();
    for (const RunRecord& r : e.runs) {
      json rj = run_json(r);
      rj["evaluations_per_s"] = evaluations_per_second({r});
      j["runs"].push_back(rj);
    }
    write_file_atomically(base + ".json", j.dump(1) + "\n");

    std::ostringstream csv;
    csv << "config";
    for (size_t t = 0; t < core::kTensorCount; ++t) csv << "," << tensor_label(t);
    csv << ",bits,successes,problems,drop,traffic_reduction,seconds,pareto\n";
    for (const auto& [g, ev] : e.evaluations) {
      const auto& genome = g;  // clang 14 cannot capture a structured binding in a lambda
      const bool on_front =
          std::any_of(e.pareto.begin(), e.pareto.end(), [&](const auto& p) { return p.first == genome; });
      csv << "\"" << genome_key(g) << "\"";
      for (int f : g) csv << "," << format_label(f);
      csv << fmt::format(",{:g},{},{},{},{:.4f},{:.3f},{}\n", true_bits(g), ev.successes, ev.problems,
                         success_drop(ev, e.baseline), traffic_reduction(g, e.traffic), ev.seconds, int(on_front));
    }
    write_file_atomically(base + ".csv", csv.str());
    write_file_atomically(base + ".md", environment_markdown(e, report, o));

    // Pareto plot: every configuration (index 0) and the front (index 1), bits against drop in %.
    std::ostringstream dat, gp;
    dat << "# bits drop_percent config\n";
    for (const auto& [g, ev] : e.evaluations)
      dat << fmt::format("{:g} {:.3f} {}\n", true_bits(g), 100.0 * success_drop(ev, e.baseline) / ev.problems,
                         genome_key(g));
    dat << "\n\n# Pareto front\n";
    for (const auto& [g, ev] : e.pareto)
      dat << fmt::format("{} {:.3f} {}\n", total_bits(g), 100.0 * success_drop(ev, e.baseline) / ev.problems,
                         genome_key(g));
    write_file_atomically(base + "_pareto.dat", dat.str());
    gp << "# gnuplot " << e.env << "_pareto.gp  ->  " << e.env << "_pareto.png\n"
       << "set terminal pngcairo size 900,600\n"
       << gnuplot_output(e.env + "_pareto.png")
       << "set xlabel 'total bits of the five tensors'\nset ylabel 'success drop below FP32 (% of problems)'\n"
       << "set key top right\nset grid\nset title 'vapr search: " << e.env << " (" << report.device << ")' noenhanced\n"
       << "plot '" << e.env << "_pareto.dat' index 0 using 1:2 with points pt 7 ps 0.6 title 'evaluated', '" << e.env
       << "_pareto.dat' index 1 using 1:2 with linespoints lw 2 pt 5 title 'Pareto front'\n";
    write_file_atomically(base + "_pareto.gp", gp.str());
    if (!gnuplot.empty() && !run_gnuplot(o.out_dir, gnuplot, e.env + "_pareto", "png") && o.progress)
      std::cerr << "[" << e.env << "] gnuplot failed; .gp, .dat and .gnuplot.log kept\n";
    write_file_atomically(
        config_dir / (e.env + ".yaml"),
        precision_yaml(e.best, "search-" + e.env,
                       fmt::format("vapr search: {}, fewest bits with no success drop ({}/{} as FP32, "
                                   "{} problems, {} on {}), {} bits, traffic reduction {:.1f}%",
                                   e.env, e.best_evaluation.successes,
                                   e.confirmed_answer() ? e.confirm_baseline.successes : e.baseline.successes,
                                   e.best_evaluation.problems, report.backend, report.device, total_bits(e.best),
                                   100 * traffic_reduction(e.best, e.traffic))));
  }
  write_file_atomically(o.out_dir / "search.md", search_markdown(report, o));
}

}  // namespace vapr::planner::search
