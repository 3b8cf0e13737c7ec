// Phase 2 of the format search: NSGA-II (pagmo) over the catalog cut to the formats at least
// as wide as each tensor's phase-1 result.
//
// Decision vector: one integer gene per tensor, an index into that tensor's allowed formats
// (narrowest first). pagmo's NSGA-II takes no constraints, so the "keep the success rate"
// requirement is an objective: minimise (total bits of the five tensors, success drop below
// the baseline as a fraction of the problems); a configuration past the work constraint
// (evaluator.h Requirement) gets 1 plus its excess added to the second, so it is worse than
// any within it. Each generation's offspring are evaluated in
// one batch (a pagmo batch fitness evaluator calling the CachedEvaluator), so they are in
// flight together. The fitness-evaluation budget is `evaluations`: a population of
// `population` and (evaluations - population) / population generations; with a fixed
// population and seed the run is deterministic, so a rerun with a larger budget replays the
// earlier generations from the cache and continues.
#pragma once

#include <array>
#include <vector>

#include "vapr/planner/search/evaluator.h"

namespace vapr::planner::search {

struct NsgaOptions {
  int evaluations = 200;  ///< fitness evaluations (cached ones included)
  int population = 20;    ///< NSGA-II population: a multiple of 4, >= 8
  unsigned seed = 1;
};

struct NsgaResult {
  std::array<std::vector<int>, core::kTensorCount> allowed;  ///< catalog indices per tensor, narrowest first
  double space_before = 0, space_after = 0;                  ///< configurations before / after the cut
  int generations = 0;
  int fitness_evaluations = 0;  ///< population + generations x population
  std::vector<Genome> final_population;
};

/// The catalog formats at least `min_width` wide, catalog (width) order.
std::vector<int> formats_at_least(int min_width);
/// Validates options; throws ConfigError.
void check_nsga_options(const NsgaOptions& options);
/// Runs NSGA-II; `min_width` per tensor from phase 1; `baseline`: what must be kept.
/// `seeded` configurations (inside the cut space, at most the population) replace the first
/// random individuals of the initial population: the search passes phase 1's combination
/// (each tensor at the split that passed), the corner of the space where the answer is
/// most likely, which random initialisation over ~10^6 configurations would rarely hit.
NsgaResult run_nsga(CachedEvaluator& evaluator, const Requirement& baseline,
                    const std::array<int, core::kTensorCount>& min_width, const NsgaOptions& options,
                    const std::vector<Genome>& seeded = {});

}  // namespace vapr::planner::search
