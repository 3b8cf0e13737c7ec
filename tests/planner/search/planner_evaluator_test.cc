// The real evaluator end to end on the CPU backend: two easy bookshelf_small_panda problems
// with small seed counts. Its FP32 successes equal plan-bench's plan_and_validate on the same
// problems, its results do not depend on the number of workers or the batch order, and a
// state file serves a repeated batch without planning again. Then a whole tiny search (one
// problem, few seeds and iterations, the smallest NSGA-II) with its files, its resume with
// zero new evaluations, and a time limit that stops it cleanly.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "vapr/planner/motion/plan_bench.h"
#include "vapr/planner/search/format_search.h"
#include "vapr/planner/search/planner_evaluator.h"
#include "tests/planner/planner_data.h"
#include "vapr/core/data_dir.h"
#include "vapr/core/precision_config.h"

namespace vapr::planner::search {
namespace {

using planner::test::panda;
const std::vector<MbmProblem>& problems() { return planner::test::mbm(); }

const motion::Validator& validator() {
  static const motion::Validator v(panda(), vapr::data_dir() / "robots" / "franka" / "spheres.yaml");
  return v;
}

PlannerEvaluatorOptions small_options(int workers) {
  PlannerEvaluatorOptions o;
  o.workers = workers;
  o.planner.ik_seeds = 32;
  o.planner.to_seeds = 2;
  o.planner.max_attempts = 1;
  o.planner.graph_samples = 150;
  return o;
}

std::map<Genome, Evaluation> run(ConfigEvaluator& evaluator, const std::vector<Genome>& batch) {
  std::map<Genome, Evaluation> out;
  evaluator.evaluate(batch, [&](size_t i, const Evaluation& e) { out[batch[i]] = e; }, {});
  return out;
}

TEST(PlannerEvaluator, CountsWhatPlanBenchCountsWhateverTheWorkers) {
  const std::vector<const MbmProblem*> subset = motion::environment_problems(problems(), "bookshelf_small_panda", 2);
  ASSERT_EQ(subset.size(), 2u);

  // plan-bench's own planning and validation of the FP32 configuration.
  auto backend = motion::make_cpu_motion_backend();
  motion::MotionPlanner planner(*backend, panda(), small_options(1).planner);
  int direct = 0;
  for (const MbmProblem* p : subset) direct += motion::plan_and_validate(planner, validator(), *p, 0.0).success;
  EXPECT_EQ(direct, 2);  // both are easy: a planner that fails them is broken

  const Genome fp32 = fp32_genome();
  const Genome destructive = single_tensor_genome(core::Tensor::kOutSpheres, find_format("E2M1"));
  PlannerEvaluator one(panda(), validator(), subset, small_options(1));
  EXPECT_EQ(one.problems(), 2);
  const std::map<Genome, Evaluation> serial = run(one, {fp32, destructive});
  PlannerEvaluator two(panda(), validator(), subset, small_options(2));
  const std::map<Genome, Evaluation> parallel = run(two, {destructive, fp32});
  ASSERT_EQ(serial.size(), 2u);
  ASSERT_EQ(parallel.size(), 2u);
  EXPECT_EQ(serial.at(fp32).successes, direct);
  EXPECT_EQ(serial.at(fp32).problems, 2);
  for (const Genome& g : {fp32, destructive})
    EXPECT_EQ(parallel.at(g).successes, serial.at(g).successes) << genome_key(g);
  EXPECT_GT(serial.at(fp32).seconds, 0);

  // Through the cache and a state file: the second pass plans nothing.
  const auto state = std::filesystem::temp_directory_path() / "vapr_search_planner_state.json";
  std::filesystem::remove(state);
  {
    EvaluationCache cache(state, {{"problems", 2}});
    CachedEvaluator ev(one, cache, "bookshelf_small_panda");
    EXPECT_EQ(ev.evaluate(fp32).successes, direct);
    EXPECT_EQ(ev.new_evaluations(), 1);
  }
  EvaluationCache cache(state, {{"problems", 2}});
  CachedEvaluator ev(one, cache, "bookshelf_small_panda");
  EXPECT_EQ(ev.evaluate(fp32).successes, direct);
  EXPECT_EQ(ev.new_evaluations(), 0);
  EXPECT_EQ(ev.cached_evaluations(), 1);
  std::filesystem::remove(state);
}

TEST(PlannerEvaluator, StopsBeforeStartingWork) {
  const std::vector<const MbmProblem*> subset = motion::environment_problems(problems(), "bookshelf_small_panda", 1);
  PlannerEvaluator evaluator(panda(), validator(), subset, small_options(2));
  int reported = 0;
  evaluator.evaluate(
      {fp32_genome()}, [&](size_t, const Evaluation&) { ++reported; }, [] { return true; });
  EXPECT_EQ(reported, 0);
}

SearchOptions tiny_search(const std::filesystem::path& dir) {
  SearchOptions o;
  o.dataset = vapr::data_dir() / "mbm" / "mb_set.json";
  o.envs = {"bookshelf_small_panda"};
  o.problems = 1;
  o.ik_seeds_override = 16;
  o.to_seeds_override = 2;
  o.evaluator.workers = 2;
  o.evaluator.planner.max_attempts = 1;
  o.evaluator.planner.ik_iterations = 30;
  o.evaluator.planner.to_iterations = 30;
  o.nsga.population = 8;
  o.nsga.evaluations = 8;
  o.state = dir / "state.json";
  o.out_dir = dir;
  o.config_dir = dir / "configs";
  o.progress = false;
  return o;
}

TEST(Search, TinyCpuSearchEndToEndAndResume) {
  const auto dir = std::filesystem::temp_directory_path() / "vapr_search_tiny";
  std::filesystem::remove_all(dir);
  const SearchOptions o = tiny_search(dir);
  ASSERT_TRUE(o.evaluator.planner.check_precision);  // the search runs with quantized checks by default
  const SearchReport first = run_search(o);
  ASSERT_TRUE(first.complete());
  ASSERT_EQ(first.envs.size(), 1u);
  {
    nlohmann::json state;
    std::ifstream(o.state) >> state;
    EXPECT_EQ(state.at("settings").at("checks"), "quantized");  // and the state file says so
    EXPECT_EQ(state.at("settings").at("dataset_hash").get<std::string>().rfind("fnv1a64:", 0), 0u);
  }
  const EnvSearch& e = first.envs[0];
  EXPECT_EQ(e.baseline.problems, 1);
  EXPECT_EQ(e.baseline.successes, 1);
  EXPECT_GT(e.new_evaluations, 20);
  EXPECT_EQ(e.cached_evaluations, 0);
  // Phase 1 is consistent with the evaluations: the split that passed keeps the baseline,
  // and every narrower probe of the bisection failed.
  for (const TensorWidth& tw : e.phase1.tensors) {
    EXPECT_EQ(format_width(tw.format), tw.width);
    for (const WidthProbe& p : tw.probes) EXPECT_EQ(p.passed, p.width >= tw.width) << p.width;
    const Genome alone = single_tensor_genome(tw.tensor, tw.format);
    const auto it =
        std::find_if(e.evaluations.begin(), e.evaluations.end(), [&](const auto& x) { return x.first == alone; });
    ASSERT_NE(it, e.evaluations.end());
    EXPECT_GE(it->second.successes, e.baseline.successes);
    // Every block format was planned on the tensor, and a block format beats the plain answer
    // only when it passes with fewer bits.
    EXPECT_EQ(tw.blocks.size(), core::kBlockFormats.size());
    for (const BlockProbe& b : tw.blocks) EXPECT_EQ(b.evaluation.problems, 1);
    if (tw.block_beats_plain >= 0) {
      EXPECT_LT(format_bits(tw.block_beats_plain), tw.width);
    }
  }
  // Answers and the front are catalog formats.
  EXPECT_FALSE(has_block_format(e.best));
  for (const auto& entry : e.pareto) EXPECT_FALSE(has_block_format(entry.first));
  // The answer has no drop and the fewest bits among the evaluated configurations without one.
  EXPECT_EQ(success_drop(e.best_evaluation, e.baseline), 0);
  for (const auto& [g, ev] : e.evaluations)
    if (success_drop(ev, e.baseline) == 0) {
      EXPECT_GE(total_bits(g), total_bits(e.best)) << genome_key(g);
    }
  EXPECT_EQ(e.phase2.fitness_evaluations, 8);
  write_search_outputs(first, o);
  for (const char* suffix : {".md", ".json", ".csv", "_pareto.dat", "_pareto.gp"})
    EXPECT_TRUE(std::filesystem::exists(dir / (std::string("bookshelf_small_panda") + suffix))) << suffix;
  EXPECT_TRUE(std::filesystem::exists(dir / "search.md"));
  {
    std::ifstream md(dir / "bookshelf_small_panda.md");
    const std::string text((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("#### Block formats per tensor"), std::string::npos);
    EXPECT_NE(text.find("mxfp4 (4.25): "), std::string::npos);
  }
  const core::PrecisionConfig best = core::load_precision_config(dir / "configs" / "bookshelf_small_panda.yaml");
  EXPECT_EQ(best.formats, genome_config(e.best, "").formats);

  // The same command again: everything from the state file, the same answer; a time limit
  // that has passed already does not stop it, since nothing new is evaluated.
  SearchOptions again = o;
  again.time_limit_s = 1e-9;
  const SearchReport second = run_search(again);
  ASSERT_TRUE(second.complete());
  EXPECT_EQ(second.envs[0].new_evaluations, 0);
  EXPECT_EQ(second.envs[0].cached_evaluations, e.new_evaluations);
  EXPECT_EQ(second.envs[0].best, e.best);
  // Its throughput is still reported: the first run's record comes from the state file, and a
  // run that evaluated nothing adds none.
  ASSERT_EQ(second.envs[0].runs.size(), 1u);
  EXPECT_EQ(second.envs[0].runs[0].new_evaluations, e.new_evaluations);
  EXPECT_GT(evaluations_per_second(second.envs[0].runs), 0.0);

  // A fresh state with that time limit stops before the first evaluation, cleanly.
  SearchOptions stopped = o;
  stopped.state = dir / "fresh_state.json";
  stopped.time_limit_s = 1e-9;
  const SearchReport third = run_search(stopped);
  EXPECT_FALSE(third.complete());
  EXPECT_FALSE(third.envs[0].stopped.empty());
  EXPECT_EQ(third.envs[0].new_evaluations, 0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace vapr::planner::search
