// `vapr search`: per environment, the FP32 baseline, phase 1 (narrowest width per tensor,
// width_search.h), the E2M1-out_spheres sanity check, phase 2 (NSGA-II over the cut catalog,
// nsga_search.h), the answer (fewest bits with no success drop), the Pareto front and the
// traffic reduction; reports as markdown, JSON, CSV, gnuplot and vapr.precision/1 YAML.
//
// Every evaluation goes through one state file (evaluator.h), so a rerun of the same command
// serves every finished evaluation from it and replays the search deterministically; a time
// limit stops cleanly between evaluations, the state saved.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vapr/planner/search/evaluator.h"
#include "vapr/planner/search/nsga_search.h"
#include "vapr/planner/search/planner_evaluator.h"
#include "vapr/planner/search/width_search.h"

namespace vapr::parallel {
class Communicator;
}

namespace vapr::planner::search {

struct SearchOptions {
  std::filesystem::path dataset;
  std::vector<std::string> envs;  ///< empty: every set of the dataset
  int problems = 20;              ///< first N problems per environment
  std::string seeds = "default";  ///< plan-bench's seed setting per environment
  int ik_seeds_override = 0, to_seeds_override = 0;
  PlannerEvaluatorOptions evaluator;  ///< backend, workers, planner options, sphere buffer
  NsgaOptions nsga;
  bool scan_widths = false;          ///< phase 1 probes every width instead of bisecting
  bool block_candidates = true;      ///< phase 1 also tries every block format per tensor
  std::filesystem::path state;       ///< empty: no state file (nothing resumable)
  std::filesystem::path out_dir;     ///< empty: no files
  std::filesystem::path config_dir;  ///< best configurations' YAML; empty: out_dir
  double time_limit_s = 0;           ///< > 0: start no evaluation after this many seconds
  bool progress = true;              ///< lines on stderr
  /// The work constraint: a configuration may cost the planner at most this fraction more work
  /// than FP32 (kernel calls weighted by a GPU's FP32 time per call); < 0: no constraint.
  double max_extra_work = 0.02;
  /// FP32 traces of each environment (<env>_<seeds>_fp32.trace.json[.gz]) giving the weights;
  /// empty: traces/h100 beside the data folder (the repository's).
  std::filesystem::path work_weights_dir;
  /// The multi-fidelity rule: > problems: after the search (screened on `problems`), the FP32
  /// baseline and every configuration of the Pareto front are planned again on the first
  /// `confirm_problems` problems, and the answer is chosen there. 0: off.
  int confirm_problems = 0;
};

struct EnvSearch {
  std::string env;
  bool complete = false;
  std::string stopped;  ///< why it stopped early ("" when complete)
  TensorTraffic traffic;
  Evaluation baseline, sanity;  ///< FP32; E2M1 for out_spheres, the rest FP32
  Requirement requirement;      ///< the baseline's successes and work (evaluator.h)
  WidthSearchResult phase1;
  NsgaResult phase2;
  Genome best{};
  Evaluation best_evaluation;
  /// The traffic model's whole-run speedup of `best` on the weights' FP32 trace and the GPU it
  /// was measured on (bytes only: FP32's kernel sequence; 0 when no trace was given).
  double predicted_speedup = 0;
  std::string predicted_on;                           ///< that GPU's profile and the trace
  std::vector<std::pair<Genome, Evaluation>> pareto;  ///< non-dominated (bits, drop), fewest bits first
  /// The multi-fidelity confirmation (SearchOptions::confirm_problems; empty when off): the
  /// baseline and the front on more problems. `best` is then the confirmed answer, and
  /// screen_best the one the screening problems alone would have chosen.
  Evaluation confirm_baseline;
  Requirement confirm_requirement;
  std::vector<std::pair<Genome, Evaluation>> confirmed;  ///< the front, in its order, on the confirm problems
  Genome screen_best{};
  Evaluation screen_best_evaluation;
  bool confirmed_answer() const { return !confirmed.empty(); }
  /// The requirement the answer was chosen under (confirmed or screening).
  const Requirement& answer_requirement() const { return confirmed_answer() ? confirm_requirement : requirement; }
  std::vector<std::pair<Genome, Evaluation>> evaluations;  ///< every configuration this run asked for
  int new_evaluations = 0, cached_evaluations = 0;         ///< this run's
  double wall_s = 0, evaluation_s = 0;                     ///< this run's
  std::vector<RunRecord> runs;                             ///< every run that evaluated (state file), this one included
};

/// The model's predicted whole-run speedup of `genome` on an FP32 trace (its GPU's profile,
/// the converter table beside the data folder, LSU placement); sets `on` to what it used.
double predicted_speedup(const Genome& genome, const std::filesystem::path& fp32_trace, std::string* on);

struct SearchReport {
  std::string backend, device;
  int workers = 1;              ///< per rank
  int ranks = 1;                ///< MPI ranks that evaluated (1: one process)
  std::vector<EnvSearch> envs;  ///< every selected environment (incomplete ones stopped by the time limit)
  double wall_s = 0;
  bool complete() const;
};

/// Validates options (problems, evaluations, population, workers, time limit); throws ConfigError.
void check_search_options(const SearchOptions& options);
/// What an evaluation depends on (the state file's settings).
nlohmann::json search_settings(const SearchOptions& options);
/// The search of one environment with any evaluator; throws SearchStopped (state saved) when
/// the evaluator's stop request cut it short. `block_candidates`: phase 1 also tries every
/// block format per tensor (width_search.h).
EnvSearch search_environment(CachedEvaluator& evaluator, const NsgaOptions& nsga, bool scan_widths,
                             const TensorTraffic& traffic, double max_extra_work = 0.02, bool block_candidates = true);
/// The multi-fidelity rule on a complete search: evaluates the baseline and every front
/// configuration through `confirm` (more problems), and makes the fewest-bits configuration that
/// keeps the confirmed baseline's successes and the work constraint the answer (FP32 when none).
void confirm_front(EnvSearch& env, CachedEvaluator& confirm, double max_extra_work);
/// The state file's environment key of an evaluation at another problem count: "env@N".
std::string fidelity_key(const std::string& env, int problems);
/// Splits a key of fidelity_key (or a plain environment: problems 0).
std::pair<std::string, int> parse_fidelity_key(const std::string& key);
/// Everything: the planner-backed search of every selected environment. With `ranks` of
/// several processes this is rank 0's part: the evaluations are planned on every rank
/// (distributed_evaluator.h), each other rank inside serve_search, and rank 0 alone keeps the
/// state file; the caller stops the other ranks afterwards (stop_evaluation_ranks), also when
/// this throws.
SearchReport run_search(const SearchOptions& options, parallel::Communicator* ranks = nullptr);
/// A rank other than 0 of a distributed search: plans what rank 0 sends until it stops the
/// ranks; returns rank 0's exit code and sets `reason`.
int serve_search(const SearchOptions& options, parallel::Communicator& ranks, std::string* reason = nullptr);

/// Drop (problems) of an evaluation below the baseline's successes, 0 when none.
int success_drop(const Evaluation& evaluation, const Evaluation& baseline);
/// The vapr.precision/1 YAML of a configuration with a comment line.
std::string precision_yaml(const Genome& genome, const std::string& name, const std::string& comment);
/// Markdown of one environment's search and of the whole report (what the command prints).
std::string environment_markdown(const EnvSearch& env, const SearchReport& report, const SearchOptions& options);
std::string search_markdown(const SearchReport& report, const SearchOptions& options);
/// Per complete environment in out_dir: ENV.md .json .csv, ENV_pareto.dat .gp (.png when gnuplot
/// runs), config_dir/ENV.yaml; and search.md for the whole run.
void write_search_outputs(const SearchReport& report, const SearchOptions& options);

}  // namespace vapr::planner::search
