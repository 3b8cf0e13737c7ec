// Phase 2: NSGA-II from pagmo over the cut catalog (nsga_search.h).
#include "vapr/planner/search/nsga_search.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include "vapr/core/error.h"

namespace vapr::planner::search {

namespace {

/// What the pagmo problem and its batch evaluator share (pagmo copies both, so they hold a pointer).
struct Context {
  CachedEvaluator* evaluator = nullptr;
  Requirement baseline;
  std::array<std::vector<int>, core::kTensorCount> allowed;

  Genome genome(const pagmo::vector_double& x, size_t offset) const {
    Genome g{};
    for (size_t t = 0; t < core::kTensorCount; ++t) {
      const int gene = static_cast<int>(std::lround(x[offset + t]));
      g[t] = allowed[t][static_cast<size_t>(std::clamp<int>(gene, 0, static_cast<int>(allowed[t].size()) - 1))];
    }
    return g;
  }
  /// Objectives of the configurations in dvs (concatenated decision vectors).
  pagmo::vector_double objectives(const pagmo::vector_double& dvs) const {
    std::vector<Genome> batch;
    for (size_t offset = 0; offset < dvs.size(); offset += core::kTensorCount) batch.push_back(genome(dvs, offset));
    const std::vector<Evaluation> results = evaluator->evaluate(batch);
    pagmo::vector_double f;
    for (size_t i = 0; i < batch.size(); ++i) {
      f.push_back(total_bits(batch[i]));
      const int drop = std::max(0, baseline.successes - results[i].successes);
      double objective = static_cast<double>(drop) / std::max(1, results[i].problems);
      // Past the work constraint: worse than any drop within it, by how far past.
      if (!baseline.work_ok(results[i])) {
        const double excess = baseline.work_ratio(results[i]) - (1.0 + baseline.max_extra_work);
        objective += 1.0 + excess;
      }
      f.push_back(objective);
    }
    return f;
  }
};

struct FormatProblem {
  const Context* context = nullptr;
  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return context->objectives(x); }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    pagmo::vector_double lo(core::kTensorCount, 0.0), hi;
    // A tensor that phase 1 left one format (FP32: no narrow width kept the rate) is a fixed
    // gene, but pagmo's NSGA-II refuses a bound range of zero; give it [0, 1], which genome()
    // clamps back to that one format (the cache serves the repeat).
    for (const std::vector<int>& a : context->allowed)
      hi.push_back(static_cast<double>(std::max<size_t>(a.size(), 2) - 1));
    return {lo, hi};
  }
  pagmo::vector_double::size_type get_nobj() const { return 2; }
  pagmo::vector_double::size_type get_nix() const { return core::kTensorCount; }
  std::string get_name() const { return "vapr per-tensor format search"; }
};

/// Batch fitness evaluation: the whole generation goes to the evaluator at once.
struct BatchFitness {
  const Context* context = nullptr;
  pagmo::vector_double operator()(const pagmo::problem&, const pagmo::vector_double& dvs) const {
    return context->objectives(dvs);
  }
};

}  // namespace

std::vector<int> formats_at_least(int min_width) {
  std::vector<int> out;
  for (int i = 0; i < static_cast<int>(core::kCatalog.size()); ++i)
    if (format_width(i) >= min_width) out.push_back(i);
  std::stable_sort(out.begin(), out.end(), [](int a, int b) { return format_width(a) < format_width(b); });
  return out;
}

void check_nsga_options(const NsgaOptions& o) {
  if (o.population < 8 || o.population % 4 != 0)
    throw ConfigError(fmt::format("--population {}: NSGA-II needs a multiple of 4, at least 8", o.population));
  if (o.evaluations < o.population)
    throw ConfigError(fmt::format("--evals {}: at least the population ({}) is needed", o.evaluations, o.population));
}

NsgaResult run_nsga(CachedEvaluator& evaluator, const Requirement& baseline,
                    const std::array<int, core::kTensorCount>& min_width, const NsgaOptions& o,
                    const std::vector<Genome>& seeded) {
  check_nsga_options(o);
  Context context;
  context.evaluator = &evaluator;
  context.baseline = baseline;
  NsgaResult result;
  result.space_before = std::pow(static_cast<double>(core::kCatalog.size()), core::kTensorCount);
  result.space_after = 1;
  for (size_t t = 0; t < core::kTensorCount; ++t) {
    context.allowed[t] = formats_at_least(min_width[t]);
    result.allowed[t] = context.allowed[t];
    result.space_after *= static_cast<double>(context.allowed[t].size());
  }
  result.generations = (o.evaluations - o.population) / o.population;
  result.fitness_evaluations = o.population * (1 + result.generations);

  const pagmo::problem problem{FormatProblem{&context}};
  const pagmo::bfe batch{BatchFitness{&context}};
  pagmo::population population(problem, batch, static_cast<pagmo::population::size_type>(o.population), o.seed);
  std::vector<pagmo::vector_double> seeds;
  for (const Genome& g : seeded) {
    if (seeds.size() >= static_cast<size_t>(o.population)) break;
    pagmo::vector_double x;
    for (size_t t = 0; t < core::kTensorCount; ++t) {
      const auto& a = context.allowed[t];
      const auto it = std::find(a.begin(), a.end(), g[t]);
      if (it == a.end())
        throw ConfigError("run_nsga: a seeded configuration lies outside the cut space: " + genome_key(g));
      x.push_back(static_cast<double>(it - a.begin()));
    }
    seeds.push_back(x);
  }
  if (!seeds.empty()) {
    pagmo::vector_double all;
    for (const auto& x : seeds) all.insert(all.end(), x.begin(), x.end());
    const pagmo::vector_double f = context.objectives(all);
    for (size_t i = 0; i < seeds.size(); ++i)
      population.set_xf(i, seeds[i], pagmo::vector_double(f.begin() + 2 * i, f.begin() + 2 * i + 2));
  }
  // Mutation probability 1/5: one gene in five on average (pagmo's 0.01 suits long real vectors).
  pagmo::nsga2 nsga(static_cast<unsigned>(result.generations), 0.95, 10., 1.0 / core::kTensorCount, 50., o.seed);
  nsga.set_bfe(batch);
  population = nsga.evolve(population);
  for (const pagmo::vector_double& x : population.get_x()) result.final_population.push_back(context.genome(x, 0));
  return result;
}

}  // namespace vapr::planner::search
