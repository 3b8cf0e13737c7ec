// The format search over MPI ranks (vapr/parallel/communicator.h): rank 0 runs the search itself
// (phases, NSGA-II, the state file) and hands the plans of each batch, (configuration,
// problem) items, to every rank, itself included; the other ranks serve them until rank 0
// says stop. The search logic is unchanged: on rank 0 a DistributedEvaluator stands where a
// PlannerEvaluator stood.
//
// Identical answers: an item's plan depends only on the configuration, the problem and the
// planner's seed, and a configuration's outcomes are combined in problem order
// (combine_outcomes), so every Evaluation, work_us included, is the one a single process
// computes, whichever rank planned which problem. The state file is rank 0's alone.
//
// Scheduling: items go out in chunks of the ranks' worker count, two chunks ahead per rank, so
// a rank finds its next chunk waiting when it finishes one; rank 0 plans chunks of the same
// queue on a helper thread while its main thread (the only one that calls MPI) hands out and
// collects the others'. A rank's error comes back as a message and is rethrown on rank 0 as
// "rank N: ..." once the chunks in flight are in; rank 0 then stops every rank with an exit
// code (stop_evaluation_ranks), so no rank is left waiting.
//
// Messages (JSON): work {"env", "items": [[config key, problem], ...]}; outcomes
// {"outcomes": [[success, seconds, work_us], ...]} with doubles as their bit patterns, or
// {"error": text}; stop {"code", "reason"}.
#pragma once

#include <functional>
#include <string>

#include "vapr/planner/search/evaluator.h"
#include "vapr/planner/search/planner_evaluator.h"

namespace vapr::parallel {
class Communicator;
}

namespace vapr::planner::search {

class DistributedEvaluator final : public ConfigEvaluator {
 public:
  /// `local` plans rank 0's share and fixes the problems; every other rank must serve `env`
  /// with the same subset and options (serve_evaluations).
  DistributedEvaluator(PlannerEvaluator& local, parallel::Communicator& comm, std::string env);
  void evaluate(const std::vector<Genome>& batch, const EvaluationDone& done, const StopRequested& stop) override;
  int problems() const override { return local_.problems(); }

 private:
  PlannerEvaluator& local_;
  parallel::Communicator& comm_;
  std::string env_;
};

/// On a rank other than 0: plans the items rank 0 sends, on the evaluator `evaluator_for`
/// gives for their environment, until rank 0 stops the ranks; returns the stop's exit code
/// (0: the search finished) and sets `reason`. Errors (of the planner or of
/// `evaluator_for`) go back to rank 0 as messages.
int serve_evaluations(parallel::Communicator& comm,
                      const std::function<PlannerEvaluator&(const std::string& env)>& evaluator_for,
                      std::string* reason = nullptr);

/// On rank 0: tells every other rank to return from serve_evaluations with `code`.
void stop_evaluation_ranks(parallel::Communicator& comm, int code, const std::string& reason);

}  // namespace vapr::planner::search
