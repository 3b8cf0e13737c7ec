// MotionBenchMaker benchmark runner (plan_bench.h).
#include "vapr/planner/motion/plan_bench.h"

#include "vapr/planner/motion/tensor_dump.h"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cstdlib>
#include <cctype>
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "vapr/core/atomic_file.h"
#include "vapr/core/data_dir.h"
#include "vapr/core/error.h"
#include "vapr/core/plot.h"
#include "vapr/core/precision_config.h"
#include "vapr/core/provenance.h"
#include "vapr/core/trace.h"
#include "vapr/core/progress.h"

namespace vapr::planner::motion {

double percentile(std::vector<double> v, double pct) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t rank = static_cast<size_t>(std::ceil(pct / 100.0 * static_cast<double>(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

namespace {

double mean(const std::vector<double>& v) {
  if (v.empty()) return 0;
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

BenchSummary summarise(const std::string& run, const std::string& set, const std::vector<const ProblemRecord*>& rs) {
  BenchSummary s;
  s.run = run;
  s.set = set;
  std::vector<double> times, attempts, lengths, motion;
  for (const ProblemRecord* r : rs) {
    if (r->skipped) {
      ++s.skipped;
      continue;
    }
    ++s.problems;
    s.success += r->success;
    s.success_no_rule += r->success_no_rule;
    times.push_back(r->planning_ms);
    attempts.push_back(r->attempts);
    if (r->success) {
      lengths.push_back(r->path_length);
      motion.push_back(r->motion_time);
    }
  }
  s.time_median = percentile(times, 50);
  s.time_p75 = percentile(times, 75);
  s.time_p98 = percentile(times, 98);
  s.time_mean = mean(times);
  s.attempts_median = percentile(attempts, 50);
  s.attempts_p75 = percentile(attempts, 75);
  s.attempts_mean = mean(attempts);
  s.path_length_mean = mean(lengths);
  s.motion_time_mean = mean(motion);
  return s;
}

double phase_ms(const Profile& p, const std::string& name) {
  const auto it = p.find(name);
  return it == p.end() ? 0.0 : it->second.ms;
}

void add_profile(Profile* into, const Profile& p) {
  for (const auto& [phase, st] : p) {
    PhaseStat& d = (*into)[phase];
    d.count += st.count;
    d.ms += st.ms;
    for (const auto& [k, ks] : st.kernels) {
      d.kernels[k].calls += ks.calls;
      d.kernels[k].ms += ks.ms;
    }
  }
}

// One environment's captured kernel calls as a folded trace file (traces/README.md).
void write_env_trace(const BenchOptions& o, const BenchRun& run, const std::string& env, const PlannerOptions& po,
                     const std::string& device, int sms, int problems, std::vector<core::KernelInvocation> calls) {
  core::Trace trace;
  const std::string storage = storage_token(run);
  const std::string gpu = device.rfind("cuda:", 0) == 0 ? device.substr(5) : device;
  nlohmann::json source = {{"gpu", gpu},
                           {"backend", o.backend},
                           {"env", env},
                           {"seeds", run.seeds},
                           {"ik_seeds", std::to_string(po.ik_seeds)},
                           {"to_seeds", std::to_string(po.to_seeds)},
                           {"storage", storage},
                           {"checks", po.check_precision ? "quantized" : "fp32"},
                           {"problems", std::to_string(problems)},
                           {"dataset", o.dataset.filename().string()},
                           {"command", o.command},
                           {"git_revision", git_revision()},
                           {"date", utc_timestamp()}};
  // The SMs the run had (a CUDA MPS slice reports its own count) and the MPS share, if any:
  // the model's SM-restricted validation reads them.
  if (sms > 0) source["sms"] = std::to_string(sms);
  if (const char* mps = std::getenv("CUDA_MPS_ACTIVE_THREAD_PERCENTAGE")) source["mps_active_thread_percentage"] = mps;
  trace.source_json = source.dump();
  if (storage != "fp32") trace.precision_json = core::precision_config_to_json(run.precision);
  trace.invocations = std::move(calls);
  const core::Trace folded = core::fold_iterations(trace);
  write_file_atomically(o.trace_dir / fmt::format("{}_{}_{}.trace.json", env, run.seeds, storage),
                        core::trace_to_json(folded));
}

}  // namespace

std::string storage_token(const BenchRun& run) {
  bool all_fp32 = true;
  for (const core::FpFormat& f : run.precision.formats) all_fp32 = all_fp32 && f.is_fp32();
  if (all_fp32) return "fp32";
  if (run.storage == StorageMode::kNative) {
    const core::FpFormat& f = run.precision.formats[0];
    if (f == core::kFp16) return "fp16";
    if (f == core::kE4M3Fn) return "fp8";
    if (f == core::kE5M2) return "fp8-e5m2";
  }
  std::string name = run.precision_name;
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-') c = '-';
  return "fake-" + name;
}

std::vector<std::string> select_environments(const std::vector<MbmProblem>& all, const std::filesystem::path& dataset,
                                             const std::vector<std::string>& envs) {
  std::vector<std::string> sets;
  for (const MbmProblem& p : all)
    if (std::find(sets.begin(), sets.end(), p.set) == sets.end()) sets.push_back(p.set);
  std::vector<std::string> chosen = envs.empty() ? sets : envs;
  for (const std::string& e : chosen)
    if (std::find(sets.begin(), sets.end(), e) == sets.end())
      throw ConfigError(
          fmt::format("{}: no environment \"{}\" (sets: {})", dataset.string(), e, fmt::join(sets, ", ")));
  return chosen;
}

std::vector<const MbmProblem*> environment_problems(const std::vector<MbmProblem>& all, const std::string& env,
                                                    int count) {
  std::vector<const MbmProblem*> problems;
  for (const MbmProblem& p : all)
    if (p.set == env && (count <= 0 || static_cast<int>(problems.size()) < count)) problems.push_back(&p);
  return problems;
}

ProblemRecord plan_and_validate(MotionPlanner& planner, const Validator& validator, const MbmProblem& p,
                                double sphere_buffer, PlanResult* result, bool skip_marked) {
  const PlannerOptions& po = planner.options();
  ProblemRecord r;
  r.set = p.set;
  r.index = p.index;
  r.ik_seeds = po.ik_seeds;
  r.to_seeds = po.to_seeds;
  if (skip_marked && p.marked_skip()) {
    r.skipped = true;
    return r;
  }
  PlanResult res = planner.plan(p);
  r.planned = res.success;
  r.attempts = res.attempts;
  r.planning_ms = res.planning_ms;
  r.ik_ms = phase_ms(res.profile, "ik");
  r.geometric_ms = phase_ms(res.profile, "geometric");
  r.trajopt_ms = phase_ms(res.profile, "trajopt");
  r.seed_kind = res.seed_kind;
  if (res.success) {
    ValidatorOptions vo;
    vo.sphere_buffer = sphere_buffer;
    vo.position_tolerance = po.position_tolerance;
    vo.rotation_tolerance = po.rotation_tolerance;
    vo.step = po.interpolation_step;
    vo.exclude_grasp_target = true;
    vo.grasp = po.grasp;
    const Verdict with_rule = validator.check(p, res.trajectory, res.dt, vo);
    vo.exclude_grasp_target = false;
    const Verdict no_rule = validator.check(p, res.trajectory, res.dt, vo);
    r.success = with_rule.success;
    r.success_no_rule = no_rule.success;
    r.reason = with_rule.reason;
    r.reason_no_rule = no_rule.reason;
    r.position_error = with_rule.position_error;
    r.rotation_error = with_rule.rotation_error;
    r.path_length = res.path_length;
    r.motion_time = res.motion_time;
  } else {
    r.reason = r.reason_no_rule = res.ik_solutions == 0 ? "no IK solution" : "no feasible trajectory";
  }
  r.ik = res.ik;
  if (result) *result = std::move(res);
  return r;
}

namespace {

// Summaries per run (in the options' order) and environment, then per run over all of them.
void summarise_report(BenchReport* report, const BenchOptions& o) {
  report->summaries.clear();
  for (const BenchRun& run : o.runs) {
    const std::string label = run.precision_name + "/" + run.seeds;
    std::vector<const ProblemRecord*> run_records;
    for (const ProblemRecord& r : report->records)
      if (r.run == label) run_records.push_back(&r);
    for (const std::string& env : report->envs) {
      std::vector<const ProblemRecord*> rs;
      for (const ProblemRecord* r : run_records)
        if (r->set == env) rs.push_back(r);
      report->summaries.push_back(summarise(label, env, rs));
    }
    report->summaries.push_back(summarise(label, "all", run_records));
  }
}

}  // namespace

BenchReport run_plan_bench(const BenchOptions& o) {
  if (o.runs.empty()) throw ConfigError("plan-bench: no runs");
  if (!o.dump_dir.empty() && o.trace_dir.empty())
    throw ConfigError("plan-bench: --dump-tensors needs --trace-dir (tensors are sampled during trace capture)");
  if (o.shard_count < 1 || o.shard_index < 0 || o.shard_index >= o.shard_count)
    throw ConfigError(fmt::format("plan-bench: shard {} of {} does not exist", o.shard_index, o.shard_count));
  if (o.shard_count > 1 && !o.trace_dir.empty())
    throw ConfigError(
        "plan-bench: --trace-dir captures one trace per run and environment in one process; run it "
        "without MPI ranks");
  // The position of a problem in the benchmark's order decides which shard plans it.
  auto in_shard = [&](size_t position) {
    return position % static_cast<size_t>(o.shard_count) == static_cast<size_t>(o.shard_index);
  };
  const std::vector<MbmProblem> all = load_mbm(o.dataset);
  const std::vector<std::string> chosen = select_environments(all, o.dataset, o.envs);
  const Robot robot = load_default_robot();
  const Validator validator(robot, vapr::data_dir() / "robots" / "franka" / "spheres.yaml");
  std::unique_ptr<MotionBackend> backend = make_motion_backend(o.backend, o.host_rank);
  const auto t_start = std::chrono::steady_clock::now();
  auto out_of_time = [&] {
    return o.time_limit_s > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count() > o.time_limit_s;
  };
  BenchReport report;
  report.backend = o.backend;
  report.device = backend->name();
  report.envs = chosen;
  // Progress: k of N problems (this shard's) planned, elapsed time and a linear estimate of the rest.
  size_t total = 0, done = 0, position = 0;
  for (size_t r = 0; r < o.runs.size(); ++r)
    for (const std::string& env : chosen)
      for (size_t k = 0; k < environment_problems(all, env, o.problems).size(); ++k) total += in_shard(position++);
  position = 0;
  auto progress_prefix = [&] {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    return "[" + core::progress_text(done, total, s) + "]";
  };
  for (const BenchRun& run : o.runs) {
    const std::string label = run.precision_name + "/" + run.seeds;
    Profile run_profile;
    for (const std::string& env : chosen) {
      PlannerOptions po = o.planner;
      apply_seed_setting(run.seeds, env, &po);
      if (o.ik_seeds_override > 0) po.ik_seeds = o.ik_seeds_override;
      if (o.to_seeds_override > 0) po.to_seeds = o.to_seeds_override;
      po.precision = run.precision;
      po.storage = run.storage;
      po.check_buffer = static_cast<float>(o.sphere_buffer);
      if (!o.trace_dir.empty()) po.kernel_timing = true;
      MotionPlanner planner(*backend, robot, po);
      backend->profiler().set_capture(o.trace_dir.empty() ? nullptr : backend.get());
      std::vector<core::KernelInvocation> captured;
      int captured_problems = 0;
      std::unique_ptr<TensorDump> dump;
      if (!o.dump_dir.empty() && storage_token(run) == "fp32")
        dump = std::make_unique<TensorDump>(*backend, o.dump_values);
      const std::vector<const MbmProblem*> problems = environment_problems(all, env, o.problems);
      // One-time warm-up (first launches, plan caches, allocator): timed and reported apart.
      // A shard warms up on its own first problem of the environment.
      for (size_t k = 0; k < problems.size(); ++k)
        if (in_shard(position + k) && !(o.skip_marked && problems[k]->marked_skip()) && !out_of_time()) {
          report.warm_up_ms.push_back({label + " " + env, planner.warm_up(*problems[k])});
          break;
        }
      for (const MbmProblem* p : problems) {
        const size_t here = position++;
        if (!in_shard(here)) continue;
        if (out_of_time()) {
          ++report.not_run;
          ++done;
          continue;
        }
        if (dump && captured_problems == 0)
          backend->profiler().set_tensor_sampler([&dump](const core::KernelInvocation& k, const KernelContext& ctx,
                                                         core::Tensor t) { dump->sample(k, ctx, t); });
        PlanResult res;
        ProblemRecord r = plan_and_validate(planner, validator, *p, o.sphere_buffer, &res, o.skip_marked);
        backend->profiler().set_tensor_sampler(nullptr);
        r.run = label;
        if (r.skipped) {
          ++done;
          report.records.push_back(r);
          report.positions.push_back(here);
          continue;
        }
        add_profile(&run_profile, res.profile);
        if (backend->profiler().capturing()) {
          std::vector<core::KernelInvocation> calls = backend->profiler().take_trace();
          captured.insert(captured.end(), std::make_move_iterator(calls.begin()), std::make_move_iterator(calls.end()));
          ++captured_problems;
        }
        ++done;
        if (o.progress)
          std::cerr << fmt::format("{} [{}] {}[{}]: {} ({}) {:.1f} ms, {} attempt(s), seed {}\n", progress_prefix(),
                                   label, env, p->index, r.success ? "ok" : "FAIL", r.success ? "valid" : r.reason,
                                   r.planning_ms, r.attempts, r.seed_kind.empty() ? "-" : r.seed_kind);
        report.records.push_back(r);
        report.positions.push_back(here);
      }
      if (backend->profiler().capturing()) {
        backend->profiler().set_capture(nullptr);
        if (captured_problems > 0)
          write_env_trace(o, run, env, po, report.device, backend->multiprocessors(), captured_problems,
                          std::move(captured));
        if (dump && dump->segments() > 0)
          dump->write(o.dump_dir / fmt::format("{}_{}_fp32", env, run.seeds), report.device);
      }
    }
    report.profiles.push_back({label, run_profile});
  }
  summarise_report(&report, o);
  return report;
}

BenchReport merge_bench_shards(std::vector<BenchReport> shards, const BenchOptions& o) {
  if (shards.empty()) throw vapr::Error("plan-bench: no shard to merge");
  BenchReport out;
  out.backend = shards.front().backend;
  out.device = shards.front().device;
  out.envs = shards.front().envs;
  out.ranks = static_cast<int>(shards.size());
  std::vector<std::pair<size_t, ProblemRecord>> records;
  for (BenchReport& shard : shards) {
    if (shard.envs != out.envs || shard.profiles.size() != o.runs.size() ||
        shard.positions.size() != shard.records.size())
      throw vapr::Error("plan-bench: the ranks' reports do not fit together (environments, runs or records)");
    out.not_run += shard.not_run;
    for (size_t i = 0; i < shard.records.size(); ++i)
      records.emplace_back(shard.positions[i], std::move(shard.records[i]));
  }
  std::sort(records.begin(), records.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (size_t i = 0; i < records.size(); ++i) {
    if (i > 0 && records[i].first == records[i - 1].first)
      throw vapr::Error(fmt::format("plan-bench: two ranks planned problem {} of the benchmark", records[i].first));
    out.positions.push_back(records[i].first);
    out.records.push_back(std::move(records[i].second));
  }
  for (size_t r = 0; r < o.runs.size(); ++r) {
    Profile sum;
    for (const BenchReport& shard : shards) add_profile(&sum, shard.profiles[r].second);
    out.profiles.push_back({shards.front().profiles[r].first, sum});
  }
  // Warm-ups in the benchmark's order (run, environment), each from the first shard that has it.
  for (const BenchRun& run : o.runs)
    for (const std::string& env : out.envs) {
      const std::string key = run.precision_name + "/" + run.seeds + " " + env;
      bool found = false;
      for (const BenchReport& shard : shards)
        for (const auto& [k, ms] : shard.warm_up_ms)
          if (!found && k == key) {
            out.warm_up_ms.push_back({k, ms});
            found = true;
          }
    }
  summarise_report(&out, o);
  return out;
}

namespace {
uint64_t bits_of(double x) { return std::bit_cast<uint64_t>(x); }
double from_bits(const nlohmann::json& j) { return std::bit_cast<double>(j.get<uint64_t>()); }
}  // namespace

std::string encode_bench_shard(const BenchReport& report) {
  using nlohmann::json;
  json j{{"backend", report.backend}, {"device", report.device},       {"not_run", report.not_run},
         {"envs", report.envs},       {"positions", report.positions}, {"records", json::array()},
         {"warm_up", json::array()},  {"profiles", json::array()}};
  for (const ProblemRecord& r : report.records)
    j["records"].push_back(
        {{"run", r.run},
         {"set", r.set},
         {"index", r.index},
         {"skipped", r.skipped},
         {"planned", r.planned},
         {"success", r.success},
         {"success_no_rule", r.success_no_rule},
         {"reason", r.reason},
         {"reason_no_rule", r.reason_no_rule},
         {"attempts", r.attempts},
         {"ik_seeds", r.ik_seeds},
         {"to_seeds", r.to_seeds},
         {"seed_kind", r.seed_kind},
         {"times", {bits_of(r.planning_ms), bits_of(r.ik_ms), bits_of(r.geometric_ms), bits_of(r.trajopt_ms)}},
         {"path",
          {bits_of(r.path_length), bits_of(r.motion_time), bits_of(r.position_error), bits_of(r.rotation_error)}},
         {"ik", {r.ik.candidates, r.ik.free, r.ik.pose_ok, r.ik.accepted}},
         {"ik_errors",
          {bits_of(r.ik.best_position_error), bits_of(r.ik.best_rotation_error),
           bits_of(r.ik.best_free_position_error)}}});
  for (const auto& [k, ms] : report.warm_up_ms) j["warm_up"].push_back({k, bits_of(ms)});
  for (const auto& [run, prof] : report.profiles) {
    json phases = json::array();
    for (const auto& [phase, st] : prof) {
      json kernels = json::array();
      for (const auto& [k, ks] : st.kernels) kernels.push_back({k, ks.calls, bits_of(ks.ms)});
      phases.push_back({phase, st.count, bits_of(st.ms), kernels});
    }
    j["profiles"].push_back({run, phases});
  }
  return j.dump();
}

BenchReport decode_bench_shard(const std::string& text) {
  using nlohmann::json;
  BenchReport report;
  try {
    const json j = json::parse(text);
    report.backend = j.at("backend").get<std::string>();
    report.device = j.at("device").get<std::string>();
    report.not_run = j.at("not_run").get<int>();
    report.envs = j.at("envs").get<std::vector<std::string>>();
    report.positions = j.at("positions").get<std::vector<size_t>>();
    for (const json& e : j.at("records")) {
      ProblemRecord r;
      r.run = e.at("run").get<std::string>();
      r.set = e.at("set").get<std::string>();
      r.index = e.at("index").get<int>();
      r.skipped = e.at("skipped").get<bool>();
      r.planned = e.at("planned").get<bool>();
      r.success = e.at("success").get<bool>();
      r.success_no_rule = e.at("success_no_rule").get<bool>();
      r.reason = e.at("reason").get<std::string>();
      r.reason_no_rule = e.at("reason_no_rule").get<std::string>();
      r.attempts = e.at("attempts").get<int>();
      r.ik_seeds = e.at("ik_seeds").get<int>();
      r.to_seeds = e.at("to_seeds").get<int>();
      r.seed_kind = e.at("seed_kind").get<std::string>();
      const json& t = e.at("times");
      r.planning_ms = from_bits(t.at(0));
      r.ik_ms = from_bits(t.at(1));
      r.geometric_ms = from_bits(t.at(2));
      r.trajopt_ms = from_bits(t.at(3));
      const json& p = e.at("path");
      r.path_length = from_bits(p.at(0));
      r.motion_time = from_bits(p.at(1));
      r.position_error = from_bits(p.at(2));
      r.rotation_error = from_bits(p.at(3));
      const json& ik = e.at("ik");
      r.ik.candidates = ik.at(0).get<int>();
      r.ik.free = ik.at(1).get<int>();
      r.ik.pose_ok = ik.at(2).get<int>();
      r.ik.accepted = ik.at(3).get<int>();
      const json& ie = e.at("ik_errors");
      r.ik.best_position_error = from_bits(ie.at(0));
      r.ik.best_rotation_error = from_bits(ie.at(1));
      r.ik.best_free_position_error = from_bits(ie.at(2));
      report.records.push_back(std::move(r));
    }
    for (const json& w : j.at("warm_up")) report.warm_up_ms.push_back({w.at(0).get<std::string>(), from_bits(w.at(1))});
    for (const json& pr : j.at("profiles")) {
      Profile prof;
      for (const json& ph : pr.at(1)) {
        PhaseStat& st = prof[ph.at(0).get<std::string>()];
        st.count = ph.at(1).get<long>();
        st.ms = from_bits(ph.at(2));
        for (const json& k : ph.at(3))
          st.kernels[k.at(0).get<std::string>()] = {k.at(1).get<long>(), from_bits(k.at(2))};
      }
      report.profiles.push_back({pr.at(0).get<std::string>(), prof});
    }
  } catch (const json::exception& e) {
    throw vapr::Error(fmt::format("plan-bench: a rank's report is malformed: {}", e.what()));
  }
  return report;
}

std::string bench_markdown(const BenchReport& report, const BenchOptions& o) {
  std::ostringstream md;
  md << fmt::format("# plan-bench: {} ({}), sphere buffer {} m, dataset {}\n\n", report.device, report.backend,
                    o.sphere_buffer, o.dataset.filename().string());
  if (report.ranks > 1) md << fmt::format("Planned by {} MPI ranks, problems dealt out in turn.\n\n", report.ranks);
  if (report.not_run > 0)
    md << fmt::format("**Time limit reached: {} problems not run (not counted below).**\n\n", report.not_run);
  md << "Success: validator with the grasp-target rule (rule) and without it (all obstacles). Planning time "
        "(ms) over all planned problems, warm-up excluded.\n\n";
  md << fmt::format("Feasibility checks (IK acceptance, trajectory check, graph edges): {}.\n\n",
                    o.planner.check_precision ? "quantized, each run's precision on every read of the five tensors"
                                              : "FP32 (--checks fp32): the precision applies to the optimisers only");
  md << "| run | env | n | skip | success (rule) | success (no rule) | t50 | t75 | t98 | attempts 50/75/mean | "
        "path (rad) | motion (s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const BenchSummary& s : report.summaries)
    md << fmt::format(
        "| {} | {} | {} | {} | {:.1f}% | {:.1f}% | {:.1f} | {:.1f} | {:.1f} | {:.0f}/{:.0f}/{:.2f} | {:.2f} | {:.2f} "
        "|\n",
        s.run, s.set, s.problems, s.skipped, s.problems ? 100.0 * s.success / s.problems : 0.0,
        s.problems ? 100.0 * s.success_no_rule / s.problems : 0.0, s.time_median, s.time_p75, s.time_p98,
        s.attempts_median, s.attempts_p75, s.attempts_mean, s.path_length_mean, s.motion_time_mean);
  md << "\nWarm-up (ms, excluded from planning time): ";
  for (size_t i = 0; i < report.warm_up_ms.size(); ++i)
    md << (i ? ", " : "") << fmt::format("{} {:.1f}", report.warm_up_ms[i].first, report.warm_up_ms[i].second);
  md << "\n\n## Phase and kernel time (summed over problems)\n\n| run | phase | kernel | calls | ms "
        "|\n|---|---|---|---|---|\n";
  for (const auto& [run, prof] : report.profiles)
    for (const auto& [phase, st] : prof) {
      md << fmt::format("| {} | {} | (phase) | {} | {:.1f} |\n", run, phase, st.count, st.ms);
      for (const auto& [k, ks] : st.kernels)
        md << fmt::format("| {} | {} | {} | {} | {} |\n", run, phase, k, ks.calls,
                          o.planner.kernel_timing ? fmt::format("{:.1f}", ks.ms) : std::string("not timed"));
    }
  return md.str();
}

void write_bench_outputs(const BenchReport& report, const BenchOptions& o) {
  if (o.out_prefix.empty()) return;
  const std::string pre = o.out_prefix.string();
  using nlohmann::json;
  json j;
  j["schema"] = "vapr.plan_bench/1";
  j["backend"] = report.backend;
  j["device"] = report.device;
  j["not_run_time_limit"] = report.not_run;
  j["ranks"] = report.ranks;  // processes that planned the problems (MPI ranks; 1: one process)
  j["dataset"] = o.dataset.string();
  j["kernel_timing"] = o.planner.kernel_timing;  // false: kernel "ms" are not measured (phases only)
  j["policies"] = {{"sphere_buffer_validator", o.sphere_buffer},
                   {"sphere_buffer_optimiser", o.planner.opt_buffer},
                   {"base_link_spheres_in_world_collision", false},
                   {"joint_limit_tolerance_rad", ValidatorOptions{}.limit_tolerance},
                   {"feasibility_checks", o.planner.check_precision ? "quantized (the run's precision)" : "fp32"},
                   {"grasp_rule",
                    "obstacle with every extent <= 10 cm within 6 cm of the goal moved 10 cm along "
                    "the hand z axis is left out (planning world; 'success'); 'success_no_rule' keeps it"},
                   {"position_tolerance_m", o.planner.position_tolerance},
                   {"rotation_tolerance_rad", o.planner.rotation_tolerance},
                   {"interpolation_step_rad", o.planner.interpolation_step},
                   {"planning_time", "host wall clock of plan(), synchronised; warm-up excluded"}};
  j["planner"] = {{"horizon", o.planner.horizon},
                  {"ik_iterations", o.planner.ik_iterations},
                  {"to_iterations", o.planner.to_iterations},
                  {"max_attempts", o.planner.max_attempts},
                  {"ik_history", o.planner.ik_lbfgs.history},
                  {"to_history", o.planner.to_lbfgs.history},
                  {"line_search_points", o.planner.ik_lbfgs.line_search.count},
                  {"geometric", o.planner.geometric},
                  {"ik_buffer_m", o.planner.ik_buffer},
                  {"limit_margin_rad", o.planner.limit_margin},
                  {"ik_activation_m", o.planner.ik_activation}};
  for (const BenchSummary& s : report.summaries)
    j["summaries"].push_back(
        {{"run", s.run},
         {"env", s.set},
         {"problems", s.problems},
         {"skipped", s.skipped},
         {"success", s.success},
         {"success_no_rule", s.success_no_rule},
         {"success_rate", s.problems ? double(s.success) / s.problems : 0.0},
         {"success_rate_no_rule", s.problems ? double(s.success_no_rule) / s.problems : 0.0},
         {"time_ms", {{"median", s.time_median}, {"p75", s.time_p75}, {"p98", s.time_p98}, {"mean", s.time_mean}}},
         {"attempts", {{"median", s.attempts_median}, {"p75", s.attempts_p75}, {"mean", s.attempts_mean}}},
         {"path_length_rad_mean", s.path_length_mean},
         {"motion_time_s_mean", s.motion_time_mean}});
  for (const auto& [k, v] : report.warm_up_ms) j["warm_up_ms"][k] = v;
  for (const auto& [run, prof] : report.profiles)
    for (const auto& [phase, st] : prof) {
      json& pj = j["profiles"][run][phase];
      pj["count"] = st.count;
      pj["ms"] = st.ms;
      for (const auto& [k, ks] : st.kernels) pj["kernels"][k] = {{"calls", ks.calls}, {"ms", ks.ms}};
    }
  auto wanted = [&](const char* f) { return std::find(o.formats.begin(), o.formats.end(), f) != o.formats.end(); };
  if (wanted("json")) write_file_atomically(pre + ".json", j.dump(1) + "\n");

  std::ostringstream csv;
  csv << "run,env,index,skipped,planned,success,success_no_rule,attempts,ik_seeds,to_seeds,planning_ms,ik_ms,"
         "geometric_ms,trajopt_ms,path_length_rad,motion_time_s,position_error_m,rotation_error_rad,seed,reason,"
         "reason_no_rule,ik_candidates,ik_free,ik_pose_ok,ik_accepted,ik_best_position_error_m,"
         "ik_best_rotation_error_rad,ik_best_free_position_error_m\n";
  for (const ProblemRecord& r : report.records)
    csv << fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{:.3f},{:.3f},{:.3f},{:.3f},{:.4f},{:.4f},{:.6f},{:.6f},{},\"{}\",\"{}\","
        "{},{},{},{},{:.6g},{:.6g},{:.6g}\n",
        r.run, r.set, r.index, int(r.skipped), int(r.planned), int(r.success), int(r.success_no_rule), r.attempts,
        r.ik_seeds, r.to_seeds, r.planning_ms, r.ik_ms, r.geometric_ms, r.trajopt_ms, r.path_length, r.motion_time,
        r.position_error, r.rotation_error, r.seed_kind, r.reason, r.reason_no_rule, r.ik.candidates, r.ik.free,
        r.ik.pose_ok, r.ik.accepted, r.ik.best_position_error, r.ik.best_rotation_error, r.ik.best_free_position_error);
  if (wanted("csv")) write_file_atomically(pre + ".csv", csv.str());
  if (wanted("md")) write_file_atomically(pre + ".md", bench_markdown(report, o));
  if (!wanted("plot")) return;

  // Time distribution: per run, sorted planning times with their cumulative fraction.
  std::ostringstream dat, gp;
  std::vector<std::string> runs;
  for (const auto& [run, prof] : report.profiles) runs.push_back(run);
  for (const std::string& run : runs) {
    std::vector<double> t;
    for (const ProblemRecord& r : report.records)
      if (r.run == run && !r.skipped) t.push_back(r.planning_ms);
    std::sort(t.begin(), t.end());
    dat << "# " << run << "\n";
    for (size_t i = 0; i < t.size(); ++i) dat << fmt::format("{:.3f} {:.5f}\n", t[i], double(i + 1) / t.size());
    dat << "\n\n";
  }
  write_file_atomically(pre + "_times.dat", dat.str());
  const std::string base = o.out_prefix.filename().string();
  gp << "# gnuplot " << base << "_times.gp  ->  " << base << "_times.png\n"
     << "set terminal pngcairo size 900,600\n"
     << gnuplot_output(base + "_times.png")
     << "set logscale x\nset xlabel 'planning time (ms)'\nset ylabel 'fraction of problems'\nset key bottom right\n"
     << "set title 'plan-bench: " << report.device << "'\nplot ";
  for (size_t i = 0; i < runs.size(); ++i)
    gp << (i ? ", " : "") << "'" << base << "_times.dat' index " << i << " with steps title '" << runs[i] << "'";
  gp << "\n";
  write_file_atomically(pre + "_times.gp", gp.str());
}

}  // namespace vapr::planner::motion
