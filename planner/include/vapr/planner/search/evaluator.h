// Evaluating configurations: the interface the search logic calls (so that it can be tested
// with a synthetic success function), the state file that caches every finished evaluation,
// and the cached front end the phases use.
//
// State file (`vapr.search-state/1`, JSON), rewritten atomically after every evaluation, so a
// crash or an interruption loses no finished evaluation:
//
//   {"schema": "vapr.search-state/1",
//    "settings": {...},                     # what an evaluation's result depends on
//    "environments": {"box_panda": {"evaluations": [
//        {"config": "E4M3,E8M23,E8M23,E8M23,E8M23", "successes": 17, "problems": 20, "seconds": 41.2}],
//      "runs": [{"new": 208, "evaluation_s": 27.8, "device": "cuda:NVIDIA H100 80GB HBM3", "workers": 8}]}}}
//
// A run over several MPI ranks adds "ranks": N to its run record (absent: one process).
//
// `runs` (optional) keeps the throughput of every run that evaluated something, so a report
// written by a later run that served everything from the cache still states evaluations/s.
//
// A state file whose settings differ from the run's is refused (ConfigError naming the file
// and the field), because its results would not be those of this run's planner.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "vapr/planner/search/search_space.h"
#include "vapr/core/atomic_file.h"

namespace vapr::planner::search {

struct Evaluation {
  int successes = 0;   ///< problems solved (validator, grasp-target rule)
  int problems = 0;    ///< problems counted
  double seconds = 0;  ///< time spent on it (summed over the problems; 0 for synthetic ones)
  /// The planner's work: its kernel calls weighted by the FP32 time per call a GPU measured
  /// (work_weights.h), summed over the problems, us; 0 when not measured.
  double work_us = 0;
};

/// What a configuration must keep of the FP32 baseline: its successes and, when the work is
/// measured, at most `max_extra_work` (a fraction) more planner work.
struct Requirement {
  int successes = 0;
  double work_us = 0;  ///< the baseline's; 0: no work constraint
  double max_extra_work = 0.02;
  bool work_ok(const Evaluation& e) const { return work_us <= 0 || e.work_us <= work_us * (1 + max_extra_work); }
  /// Work over the baseline's (0 when not measured).
  double work_ratio(const Evaluation& e) const { return work_us > 0 ? e.work_us / work_us : 0.0; }
  bool kept(const Evaluation& e) const { return e.successes >= successes && work_ok(e); }
};

/// One run's share of an environment's evaluations: how many it evaluated, and in how long.
struct RunRecord {
  int new_evaluations = 0;
  double evaluation_s = 0;  ///< wall time spent waiting for the evaluator
  std::string device;
  int workers = 1;  ///< per rank
  int ranks = 1;    ///< MPI ranks (distributed_evaluator.h); kept in the state file when > 1
};

/// Evaluations per second over runs (0 when none took any time).
double evaluations_per_second(const std::vector<RunRecord>& runs);
/// A run record as the state file (and the search's JSON report) hold it.
nlohmann::json run_json(const RunRecord& run);

/// Called once per finished evaluation with its index in the batch; calls are serialised.
using EvaluationDone = std::function<void(size_t index, const Evaluation& evaluation)>;
/// Polled before starting work; once true, no new evaluation is started.
using StopRequested = std::function<bool()>;

class ConfigEvaluator {
 public:
  virtual ~ConfigEvaluator() = default;
  /// Evaluates every configuration of `batch` (in any order, possibly concurrently) and
  /// reports each through `done` as it finishes. Configurations not finished when `stop`
  /// turns true are not reported.
  virtual void evaluate(const std::vector<Genome>& batch, const EvaluationDone& done, const StopRequested& stop) = 0;
  /// Problems each evaluation counts.
  virtual int problems() const = 0;
};

/// A synthetic evaluator: successes = f(genome) out of `problems`, one at a time (tests).
class FunctionEvaluator final : public ConfigEvaluator {
 public:
  FunctionEvaluator(int problems, std::function<int(const Genome&)> successes,
                    std::function<double(const Genome&)> work_us = {})
      : problems_(problems), successes_(std::move(successes)), work_us_(std::move(work_us)) {}
  void evaluate(const std::vector<Genome>& batch, const EvaluationDone& done, const StopRequested& stop) override;
  int problems() const override { return problems_; }
  int calls() const { return calls_; }

 private:
  int problems_;
  std::function<int(const Genome&)> successes_;
  std::function<double(const Genome&)> work_us_;
  int calls_ = 0;
};

/// The evaluations of every environment, backed by the state file (none: memory only).
class EvaluationCache {
 public:
  /// Loads `path` when it exists (checking schema, fields and that its settings equal
  /// `settings`); throws ConfigError naming the file and the field.
  EvaluationCache(std::filesystem::path path, nlohmann::json settings);

  const Evaluation* find(const std::string& env, const Genome& genome) const;
  /// Records an evaluation and rewrites the state file atomically. Thread-safe.
  void store(const std::string& env, const Genome& genome, const Evaluation& evaluation);
  size_t size(const std::string& env) const;
  /// Appends a run's record to an environment and rewrites the state file. Thread-safe.
  void add_run(const std::string& env, const RunRecord& run);
  std::vector<RunRecord> runs(const std::string& env) const;
  const std::filesystem::path& path() const { return path_; }

 private:
  void save() const;
  std::filesystem::path path_;
  std::unique_ptr<FileLock> lock_;  ///< held while the cache lives: one run per state file
  nlohmann::json settings_;
  std::map<std::string, std::map<std::string, Evaluation>> envs_;  ///< env -> genome key -> result
  std::map<std::string, std::vector<RunRecord>> runs_;
  mutable std::mutex mutex_;
};

/// Thrown when the stop request (time limit) left configurations of a batch unevaluated;
/// every finished evaluation is in the state file by then.
class SearchStopped : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The phases' view of one environment: serves repeated configurations from the cache, sends
/// the rest to the evaluator in one batch, stores each result as it finishes.
class CachedEvaluator {
 public:
  /// `progress` (may be empty) gets one line per evaluation served or finished.
  CachedEvaluator(ConfigEvaluator& inner, EvaluationCache& cache, std::string env, StopRequested stop = {},
                  std::function<void(const std::string&)> progress = {});

  /// Results in batch order; throws SearchStopped when the stop request left some out.
  std::vector<Evaluation> evaluate(const std::vector<Genome>& batch);
  Evaluation evaluate(const Genome& genome) { return evaluate(std::vector<Genome>{genome}).front(); }

  int problems() const { return inner_.problems(); }
  const std::string& env() const { return env_; }
  /// A progress line of the phases ("[env] " prefixed).
  void note(const std::string& line) const {
    if (progress_) progress_("[" + env_ + "] " + line);
  }
  /// The progress lines' N: this environment's distinct configurations will be at most `n`
  /// (0: unknown, no N and no estimate printed).
  void expect_at_most(int n) { expected_ = n; }
  int new_evaluations() const { return new_; }
  int cached_evaluations() const { return cached_; }
  /// Wall time spent waiting for the evaluator (s).
  double evaluation_seconds() const { return seconds_; }
  /// Every configuration this run asked for, with its result.
  const std::map<Genome, Evaluation>& seen() const { return seen_; }

 private:
  ConfigEvaluator& inner_;
  EvaluationCache& cache_;
  std::string env_;
  StopRequested stop_;
  std::function<void(const std::string&)> progress_;
  int new_ = 0, cached_ = 0, expected_ = 0;
  double seconds_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::map<Genome, Evaluation> seen_;
};

}  // namespace vapr::planner::search
