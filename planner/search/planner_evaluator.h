// The real evaluator of the format search: plans an environment's problem subset under a
// configuration (fake-quant storage of the five tensors) and counts the trajectories the
// independent validator accepts with the grasp-target rule, exactly as plan-bench does
// (planner/motion/plan_bench.h plan_and_validate).
//
// Concurrency: `workers` threads, each with its own MotionBackend (the CUDA one owns its own
// stream), take (configuration, problem) items from one queue, so several configurations
// are in flight at once and a batch keeps every worker busy. Each item plans with a fresh
// MotionPlanner (its buffers come from a per-worker recycling allocator, so no device
// allocation or free happens after the first items); a plan depends only on the
// configuration, the problem and the planner's seed, so results do not depend on the
// number of workers or the order of the items.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "planner/motion/motion_backend.h"
#include "planner/motion/motion_planner.h"
#include "planner/motion/validator.h"
#include "planner/search/evaluator.h"
#include "planner/search/work_weights.h"

namespace vapr::planner::search {

struct PlannerEvaluatorOptions {
  std::string backend = "cpu";
  int workers = 1;
  motion::PlannerOptions planner;  ///< precision and storage are set per configuration
  double sphere_buffer = 0.0;      ///< the validator's and the checks' sphere buffer (m)
  std::shared_ptr<const WorkWeights> work_weights;  ///< null: work not measured (Evaluation::work_us 0)
};

class PlannerEvaluator final : public ConfigEvaluator {
 public:
  /// `problems`: the subset; robot and validator outlive this.
  PlannerEvaluator(const Robot& robot, const motion::Validator& validator, std::vector<const MbmProblem*> problems,
                   const PlannerEvaluatorOptions& options);
  ~PlannerEvaluator() override;

  void evaluate(const std::vector<Genome>& batch, const EvaluationDone& done, const StopRequested& stop) override;
  int problems() const override { return static_cast<int>(problems_.size()); }
  std::string device() const;

 private:
  class Worker;
  const Robot& robot_;
  const motion::Validator& validator_;
  std::vector<const MbmProblem*> problems_;
  PlannerEvaluatorOptions options_;
  std::vector<std::unique_ptr<Worker>> workers_;
};

}  // namespace vapr::planner::search
