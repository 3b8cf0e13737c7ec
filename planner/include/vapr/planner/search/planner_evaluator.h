// The real evaluator of the format search: plans an environment's problem subset under a
// configuration (fake-quant storage of the five tensors) and counts the trajectories the
// independent validator accepts with the grasp-target rule, exactly as plan-bench does
// (vapr/planner/motion/plan_bench.h plan_and_validate).
//
// Concurrency: `workers` threads, each with its own MotionBackend (the CUDA one owns its own
// stream), take (configuration, problem) items from one queue, so several configurations
// are in flight at once and a batch keeps every worker busy. Each item plans with a fresh
// MotionPlanner (its buffers come from a per-worker recycling allocator, so no device
// allocation or free happens after the first items); a plan depends only on the
// configuration, the problem and the planner's seed, and a configuration's per-problem
// results are summed in problem order, so results do not depend on the number of workers,
// the order of the items, or which process planned them (distributed_evaluator.h hands the
// same items to MPI ranks).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "vapr/planner/motion/motion_backend.h"
#include "vapr/planner/motion/motion_planner.h"
#include "vapr/planner/motion/validator.h"
#include "vapr/planner/search/evaluator.h"
#include "vapr/planner/search/work_weights.h"

namespace vapr::planner::search {

struct PlannerEvaluatorOptions {
  std::string backend = "cpu";
  int workers = 1;
  motion::PlannerOptions planner;                   ///< precision and storage are set per configuration
  double sphere_buffer = 0.0;                       ///< the validator's and the checks' sphere buffer (m)
  std::shared_ptr<const WorkWeights> work_weights;  ///< null: work not measured (Evaluation::work_us 0)
  int host_rank = 0;  ///< this process's rank on its host: the CUDA backend's device (make_motion_backend)
};

/// One plan of an evaluation: a configuration on one problem of the subset.
struct PlanItem {
  Genome genome{};
  int problem = 0;  ///< index into the evaluator's problems
};

/// What one plan contributes to its configuration's Evaluation.
struct PlanOutcome {
  bool success = false;
  double seconds = 0;
  double work_us = 0;
};

/// A configuration's Evaluation from its outcomes, one per problem in problem order (summed
/// in that order, so the floating-point sums do not depend on who planned what when).
Evaluation combine_outcomes(const std::vector<PlanOutcome>& per_problem);

class PlannerEvaluator final : public ConfigEvaluator {
 public:
  /// `problems`: the subset; robot and validator outlive this.
  PlannerEvaluator(const Robot& robot, const motion::Validator& validator, std::vector<const MbmProblem*> problems,
                   const PlannerEvaluatorOptions& options);
  ~PlannerEvaluator() override;

  void evaluate(const std::vector<Genome>& batch, const EvaluationDone& done, const StopRequested& stop) override;
  int problems() const override { return static_cast<int>(problems_.size()); }
  std::string device() const;
  int workers() const { return static_cast<int>(workers_.size()); }

  /// Plans every item on the workers (in any order) and reports each through `done` with its
  /// index (calls serialised); items not started when `stop` turns true are not reported. The
  /// first error of a worker is rethrown once the others have stopped. Throws ConfigError for
  /// a problem index outside the subset.
  void plan(const std::vector<PlanItem>& items, const std::function<void(size_t, const PlanOutcome&)>& done,
            const StopRequested& stop);

 private:
  class Worker;
  const Robot& robot_;
  const motion::Validator& validator_;
  std::vector<const MbmProblem*> problems_;
  PlannerEvaluatorOptions options_;
  std::vector<std::unique_ptr<Worker>> workers_;
};

}  // namespace vapr::planner::search
