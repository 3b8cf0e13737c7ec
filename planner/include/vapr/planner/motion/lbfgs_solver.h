// Batched L-BFGS driver: the optimiser state of many seeds in the backend's memory, and the
// kernel sequence of one iteration (direction, candidates, evaluation, reduction, selection)
// issued without host synchronisation. The objective evaluates B x L candidates at once
// (B seeds x L line-search step scales), which is the batch the cost kernels see.
#pragma once

#include <vector>

#include "vapr/planner/motion/motion_backend.h"

namespace vapr::planner::motion {

struct LbfgsOptions {
  int history = 8;  ///< m, 1..kMaxHistory
  LineSearch line_search;
};

/// A batch cost function: candidates are written to candidates() ([seeds*L, n]); evaluate()
/// computes their costs and gradients ([seeds*L, n], unmasked) and says where they are.
class BatchObjective {
 public:
  virtual ~BatchObjective() = default;
  virtual float* candidates() = 0;
  virtual ReduceInputs evaluate(const float** grad) = 0;
};

class LbfgsSolver {
 public:
  /// Buffers for up to max_seeds seeds of n variables; throws ConfigError on bad options.
  LbfgsSolver(MotionBackend& backend, int max_seeds, int n, const LbfgsOptions& options);
  ~LbfgsSolver();
  LbfgsSolver(const LbfgsSolver&) = delete;
  LbfgsSolver& operator=(const LbfgsSolver&) = delete;

  /// Starts `seeds` problems at x0 ([seeds, n], host); mask [n] (1 free, 0 fixed) or empty.
  void reset(int seeds, const std::vector<float>& x0, const std::vector<float>& mask = {});
  /// Evaluates the start (first call after reset) and runs `iterations` iterations.
  void run(BatchObjective& objective, int iterations);

  std::vector<float> x();  ///< [seeds, n] (synchronising)
  std::vector<float> f();  ///< [seeds]
  int seeds() const { return view_.seeds; }
  int n() const { return view_.n; }
  const LbfgsView& view() const { return view_; }
  const LineSearch& line_search() const { return options_.line_search; }
  int candidates_per_seed() const { return options_.line_search.count; }

 private:
  void step(BatchObjective& objective, bool first);
  /// Curvature pairs held, averaged over the seeds (synchronising; for trace capture).
  double mean_pairs_held();

  MotionBackend& backend_;
  LbfgsOptions options_;
  int max_seeds_;
  LbfgsView view_;
  float* mask_ = nullptr;
  float* cand_cost_ = nullptr;
  float* cand_slope_ = nullptr;
  bool evaluated_ = false;
};

}  // namespace vapr::planner::motion
