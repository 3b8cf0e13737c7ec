// The format search's logic with synthetic success functions (no planner): phase 1's binary
// search over widths, its non-monotonic report, the scan, NSGA-II finding the fewest-bits
// configuration with no drop, the state file (resume with zero new evaluations, a stop that
// loses nothing, bad files named with their field), the YAML answer and the traffic model.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>

#include "vapr/planner/search/format_search.h"
#include "vapr/core/error.h"
#include "vapr/core/precision_config.h"

namespace vapr::planner::search {
namespace {

using core::Tensor;

int width_of(const Genome& g, Tensor t) { return format_width(g[static_cast<int>(t)]); }

/// 10/10 when every tensor is at least its needed width, 5/10 otherwise.
std::function<int(const Genome&)> needs_widths(std::array<int, 5> need) {
  return [need](const Genome& g) {
    for (size_t t = 0; t < 5; ++t)
      if (format_width(g[t]) < need[t]) return 5;
    return 10;
  };
}

std::filesystem::path temp_file(const std::string& name) {
  const auto p = std::filesystem::temp_directory_path() / ("vapr_search_test_" + name);
  std::filesystem::remove(p);
  return p;
}

TEST(SearchSpace, CatalogWidthsAndKeys) {
  EXPECT_EQ(catalog_widths(), (std::vector<int>{4, 5, 6, 8, 10, 16, 32}));
  EXPECT_EQ(formats_of_width(8).size(), 5u);
  EXPECT_EQ(formats_of_width(10).size(), 7u);
  EXPECT_EQ(formats_of_width(7).size(), 0u);
  EXPECT_EQ(total_bits(fp32_genome()), 160);
  const Genome g = single_tensor_genome(Tensor::kOutVec, find_format("e4m3"));
  EXPECT_EQ(genome_key(g), "E8M23,E8M23,E4M3,E8M23,E8M23");
  EXPECT_EQ(parse_genome_key(genome_key(g), "test"), g);
  EXPECT_THROW(parse_genome_key("E8M23,E8M23", "test"), ConfigError);
  EXPECT_THROW(parse_genome_key("E8M23,E8M23,E9M1,E8M23,E8M23", "test"), ConfigError);
}

TEST(SearchSpace, TrafficFollowsPacking) {
  motion::PlannerOptions po;
  const TensorTraffic tt = tensor_traffic(po, 59);
  Genome all;
  all.fill(find_format("E2M1"));
  EXPECT_NEAR(traffic_reduction(all, tt), 1.0 - 1.0 / 8, 1e-6);  // 8 codes per word
  all.fill(find_format("E5M10"));
  EXPECT_NEAR(traffic_reduction(all, tt), 0.5, 1e-6);
  all.fill(find_format("E2M7"));
  EXPECT_NEAR(traffic_reduction(all, tt), 1.0 - 1.0 / 3, 1e-4);  // 3 FP10 codes per word
  EXPECT_DOUBLE_EQ(traffic_reduction(fp32_genome(), tt), 0.0);
  // closest_pt lives in IK (100 seeds, one step), closest_pt_swept in trajectory optimisation
  // (2 seeds x 32 steps), both 100 iterations: their weights are 100 : 64.
  const double ik_only = traffic_reduction(single_tensor_genome(Tensor::kClosestPt, find_format("E2M1")), tt);
  const double swept = traffic_reduction(single_tensor_genome(Tensor::kClosestPtSwept, find_format("E2M1")), tt);
  EXPECT_GT(swept, 0);
  EXPECT_NEAR(ik_only / swept, 100.0 / 64.0, 1e-9);
  // out_spheres is in both phases: 164 of the 3 x 164 + 100 + 64 parts.
  EXPECT_NEAR(traffic_reduction(single_tensor_genome(Tensor::kOutSpheres, find_format("E2M1")), tt),
              0.875 * 164.0 / (3 * 164 + 100 + 64), 1e-9);
}

TEST(WidthSearch, BinarySearchFindsEachTensorsNarrowestWidth) {
  FunctionEvaluator f(10, needs_widths({8, 4, 5, 16, 32}));
  EvaluationCache cache({}, {});
  CachedEvaluator ev(f, cache, "synthetic");
  const WidthSearchResult r = search_widths(ev, Requirement{10});
  const std::array<int, 5> expected = {8, 4, 5, 16, 32};
  for (size_t t = 0; t < 5; ++t) {
    EXPECT_EQ(r.tensors[t].width, expected[t]) << core::kTensorNames[t];
    EXPECT_TRUE(r.tensors[t].non_monotonic.empty());
    EXPECT_EQ(format_width(r.tensors[t].format), expected[t]);
  }
  // Bisection over 7 widths probes at most 3 per tensor; a scan probes all 6 below FP32.
  for (const TensorWidth& tw : r.tensors) EXPECT_LE(tw.probes.size(), 3u);
  FunctionEvaluator g(10, needs_widths({8, 4, 5, 16, 32}));
  EvaluationCache cache2({}, {});
  CachedEvaluator ev2(g, cache2, "synthetic");
  const WidthSearchResult scanned = search_widths(ev2, Requirement{10}, true);
  for (size_t t = 0; t < 5; ++t) EXPECT_EQ(scanned.tensors[t].width, expected[t]);
  EXPECT_GT(g.calls(), f.calls());
}

TEST(WidthSearch, ItsBoundOnEvaluationsHoldsAndIsReached) {
  // The progress lines' N: for every needed width the search asks for no more configurations
  // than the bound, and the costliest needed width asks for exactly that many.
  for (const bool scan : {false, true})
    for (const bool blocks : {false, true}) {
      int most = 0;
      for (int need : catalog_widths()) {
        FunctionEvaluator f(10, needs_widths({need, need, need, need, need}));
        EvaluationCache cache({}, {});
        CachedEvaluator ev(f, cache, "synthetic");
        search_widths(ev, Requirement{10}, scan, blocks);
        EXPECT_LE(ev.new_evaluations(), width_search_evaluations_at_most(scan, blocks)) << need;
        most = std::max(most, ev.new_evaluations());
      }
      EXPECT_EQ(most, width_search_evaluations_at_most(scan, blocks)) << scan << blocks;
    }
}

TEST(WidthSearch, AWidthPassesWhenAnyOfItsSplitsKeepsTheRate) {
  // At width 8 only E4M3 keeps the rate for out_spheres; narrower widths never do.
  FunctionEvaluator f(10, [](const Genome& g) {
    const int i = g[0];
    if (format_width(i) < 8) return 3;
    if (format_width(i) == 8) return format_label(i) == "E4M3" ? 10 : 7;
    return 10;
  });
  EvaluationCache cache({}, {});
  CachedEvaluator ev(f, cache, "synthetic");
  const WidthSearchResult r = search_widths(ev, Requirement{10});
  EXPECT_EQ(r.tensors[0].width, 8);
  EXPECT_EQ(format_label(r.tensors[0].format), "E4M3");
  const WidthProbe& probe8 = *std::find_if(r.tensors[0].probes.begin(), r.tensors[0].probes.end(),
                                           [](const WidthProbe& p) { return p.width == 8; });
  EXPECT_TRUE(probe8.passed);
  EXPECT_EQ(probe8.splits.size(), 5u);  // every split of the width is evaluated
}

TEST(WidthSearch, ABlockFormatBeatsThePlainAnswerOnlyWithFewerBitsAtEqualSuccess) {
  // Plain formats: out_spheres needs 8 bits, the rest 4. Block formats pass everywhere but on
  // closest_pt, where only mxfp8e4m3 (8.25 bits) does.
  FunctionEvaluator f(10, [](const Genome& g) {
    for (size_t t = 0; t < 5; ++t) {
      if (is_block_format(g[t])) {
        if (t == static_cast<size_t>(Tensor::kClosestPt) && format_label(g[t]) != "mxfp8e4m3") return 6;
      } else if (format_width(g[t]) < (t == 0 ? 8 : 4)) {
        return 5;
      }
    }
    return 10;
  });
  EvaluationCache cache({}, {});
  CachedEvaluator ev(f, cache, "synthetic");
  const WidthSearchResult r = search_widths(ev, Requirement{10});
  const TensorWidth& spheres = r.tensors[static_cast<int>(Tensor::kOutSpheres)];
  ASSERT_EQ(spheres.blocks.size(), core::kBlockFormats.size());
  EXPECT_EQ(spheres.width, 8);
  // mxfp4 (4.25 bits) is the fewest-bits passing block format and beats plain 8 bits.
  EXPECT_EQ(spheres.block_beats_plain, find_format("mxfp4"));
  EXPECT_DOUBLE_EQ(format_bits(find_format("mxfp4")), 4.25);
  EXPECT_DOUBLE_EQ(format_bits(find_format("nvfp4")), 4.5);
  // Plain 4 bits: no block format has fewer bits.
  EXPECT_EQ(r.tensors[static_cast<int>(Tensor::kGradOutSpheres)].block_beats_plain, -1);
  // closest_pt: the one passing block format has more bits than plain 4.
  const TensorWidth& closest = r.tensors[static_cast<int>(Tensor::kClosestPt)];
  EXPECT_EQ(closest.block_beats_plain, -1);
  EXPECT_EQ(std::count_if(closest.blocks.begin(), closest.blocks.end(), [](const BlockProbe& b) { return b.passed; }),
            1);
  // Without block candidates nothing is tried.
  FunctionEvaluator g(10, [](const Genome&) { return 10; });
  EvaluationCache cache2({}, {});
  CachedEvaluator ev2(g, cache2, "synthetic");
  EXPECT_TRUE(search_widths(ev2, Requirement{10}, false, false).tensors[0].blocks.empty());
}

TEST(SearchSpace, BlockFormatsInGenomesConfigsAndTraffic) {
  Genome g = single_tensor_genome(Tensor::kOutVec, find_format("MXFP4"));
  EXPECT_TRUE(is_block_format(g[static_cast<int>(Tensor::kOutVec)]));
  EXPECT_EQ(genome_key(g), "E8M23,E8M23,mxfp4,E8M23,E8M23");
  EXPECT_EQ(parse_genome_key(genome_key(g), "test"), g);
  const core::PrecisionConfig c = genome_config(g, "x");
  ASSERT_TRUE(c.block(Tensor::kOutVec).has_value());
  EXPECT_EQ(c.format(Tensor::kOutVec), core::kE2M1Fn);
  const TensorTraffic tt = tensor_traffic(motion::PlannerOptions{}, 59);
  const uint64_t v = tt.ik_values[static_cast<int>(Tensor::kOutVec)],
                 w = tt.to_values[static_cast<int>(Tensor::kOutVec)];
  const double fp32 = traffic_bytes(fp32_genome(), tt);
  EXPECT_DOUBLE_EQ(fp32 - traffic_bytes(g, tt), double(4 * v - core::kMxfp4.packed_bytes(v)) * tt.ik_iterations +
                                                    double(4 * w - core::kMxfp4.packed_bytes(w)) * tt.to_iterations);
}

TEST(WidthSearch, ReportsNonMonotonicSuccess) {
  // out_spheres' best successes by width: 4:5 5:6 6:10 8:9 10:8 16:10 32:10. Baseline 10.
  const std::map<int, int> by_width = {{4, 5}, {5, 6}, {6, 10}, {8, 9}, {10, 8}, {16, 10}, {32, 10}};
  auto success = [&](const Genome& g) { return by_width.at(format_width(g[0])); };
  {
    // Bisection probes 8 (9: fail), 16 (pass), 10 (8: fail): it answers 16, and 10 did worse than 8.
    FunctionEvaluator f(10, success);
    EvaluationCache cache({}, {});
    CachedEvaluator ev(f, cache, "synthetic");
    const TensorWidth tw = search_widths(ev, Requirement{10}).tensors[0];
    EXPECT_EQ(tw.width, 16);
    EXPECT_EQ(tw.non_monotonic, std::vector<int>{10});
  }
  {
    // The scan finds the narrower pass at 6 and reports 8 and 10 as worse than it.
    FunctionEvaluator f(10, success);
    EvaluationCache cache({}, {});
    CachedEvaluator ev(f, cache, "synthetic");
    const TensorWidth tw = search_widths(ev, Requirement{10}, true).tensors[0];
    EXPECT_EQ(tw.width, 6);
    EXPECT_EQ(tw.non_monotonic, (std::vector<int>{8, 10}));
  }
}

/// Phase 1 sees each tensor alone (out_spheres >= 8, grad 4, out_vec 4, closest_pt 5,
/// closest_pt_swept 6); together out_spheres + out_vec need 14 bits, so the all-narrowest
/// 27-bit configuration drops and the fewest-bits configuration with no drop has 29 bits.
int interacting(const Genome& g) {
  const std::array<int, 5> need = {8, 4, 4, 5, 6};
  int deficit = 0;
  for (size_t t = 0; t < 5; ++t) deficit += std::max(0, need[t] - format_width(g[t]));
  if (width_of(g, Tensor::kOutSpheres) + width_of(g, Tensor::kOutVec) < 14) deficit += 2;
  return std::max(0, 20 - 3 * deficit);
}

// The work constraint: a configuration that solves as many problems but costs the planner more
// than 2% extra work (here: out_spheres narrower than 10 bits makes it work 10% more) is no
// answer, and the search finds the fewest bits among those within it.
TEST(SearchLogic, AnswersKeepThePlannersWorkWithinTheConstraint) {
  auto work = [](const Genome& g) { return width_of(g, Tensor::kOutSpheres) < 10 ? 110.0 : 100.0; };
  FunctionEvaluator f(20, interacting, work);
  EvaluationCache cache({}, {});
  CachedEvaluator ev(f, cache, "synthetic");
  NsgaOptions nsga;
  nsga.evaluations = 400;
  nsga.population = 20;
  const EnvSearch r = search_environment(ev, nsga, false, tensor_traffic(motion::PlannerOptions{}, 59), 0.02);
  ASSERT_TRUE(r.complete);
  EXPECT_EQ(r.requirement.work_us, 100.0);
  EXPECT_GE(width_of(r.best, Tensor::kOutSpheres), 10) << genome_key(r.best);
  EXPECT_EQ(interacting(r.best), 20);
  EXPECT_EQ(r.phase1.tensors[0].width, 10);  // out_spheres: 8 bits keep the successes, not the work
  for (const auto& [g, e] : r.pareto) EXPECT_TRUE(r.requirement.work_ok(e)) << genome_key(g);
  // Without the constraint the same search answers with 8 bits for out_spheres.
  EvaluationCache cache2({}, {});
  CachedEvaluator ev2(f, cache2, "synthetic");
  const EnvSearch free = search_environment(ev2, nsga, false, tensor_traffic(motion::PlannerOptions{}, 59), -1);
  EXPECT_EQ(width_of(free.best, Tensor::kOutSpheres), 8) << genome_key(free.best);
}

// The multi-fidelity rule: the screening front is planned again on more problems and the
// answer chosen there. A front entry that dropped on the screening problems but keeps the
// baseline on the larger set becomes the answer; an answer that drops there is replaced (FP32
// when nothing on the front keeps the baseline).
TEST(SearchLogic, ConfirmationOnMoreProblemsChoosesTheAnswer) {
  FunctionEvaluator screen(20, interacting);
  EvaluationCache cache({}, {});
  CachedEvaluator ev(screen, cache, "synthetic");
  NsgaOptions nsga;
  nsga.evaluations = 400;
  nsga.population = 20;
  const EnvSearch screened = search_environment(ev, nsga, false, tensor_traffic(motion::PlannerOptions{}, 59), -1);
  ASSERT_TRUE(screened.complete);
  ASSERT_GE(screened.pareto.size(), 2u);
  const Genome answer = screened.best, narrower = screened.pareto[screened.pareto.size() - 2].first;
  ASSERT_GT(success_drop(screened.pareto[screened.pareto.size() - 2].second, screened.baseline), 0);

  auto confirm_with = [&](std::function<int(const Genome&)> successes, const std::string& key) {
    FunctionEvaluator more(80, std::move(successes));
    CachedEvaluator confirm(more, cache, key);
    EnvSearch e = screened;
    confirm_front(e, confirm, -1);
    EXPECT_EQ(confirm.new_evaluations(), static_cast<int>(screened.pareto.size()) + 1);  // baseline + front
    EXPECT_EQ(e.confirm_baseline.problems, 80);
    EXPECT_EQ(e.screen_best, answer);
    EXPECT_EQ(e.confirmed.size(), screened.pareto.size());
    return e;
  };
  // Larger set agrees with the screening: the same answer, judged on 80 problems.
  EnvSearch same = confirm_with([](const Genome& g) { return 4 * interacting(g); }, fidelity_key("synthetic", 80));
  EXPECT_EQ(same.best, answer);
  EXPECT_EQ(same.best_evaluation.problems, 80);
  // The narrower front entry keeps all 80 (its screening drop was noise): it is the answer.
  EnvSearch narrower_wins = confirm_with([&](const Genome& g) { return g == narrower ? 80 : 4 * interacting(g); },
                                         fidelity_key("synthetic2", 80));
  EXPECT_EQ(narrower_wins.best, narrower) << genome_key(narrower_wins.best);
  EXPECT_LT(total_bits(narrower_wins.best), total_bits(answer));
  // The screening answer drops one of 80 and nothing else on the front keeps them: FP32.
  EnvSearch none = confirm_with([&](const Genome& g) { return 4 * interacting(g) - (g == answer ? 1 : 0); },
                                fidelity_key("synthetic3", 80));
  EXPECT_EQ(none.best, fp32_genome());
  EXPECT_EQ(none.best_evaluation.successes, 80);
  const std::string md = environment_markdown(none, SearchReport{}, SearchOptions{});
  EXPECT_NE(md.find("confirmed on 80 problems"), std::string::npos);
  EXPECT_NE(md.find("Multi-fidelity rule: the search screened on 20 problems"), std::string::npos);
}

TEST(SearchLogic, FidelityKeysRoundTrip) {
  EXPECT_EQ(fidelity_key("box_panda", 100), "box_panda@100");
  EXPECT_EQ(parse_fidelity_key("box_panda@100"), std::make_pair(std::string("box_panda"), 100));
  EXPECT_EQ(parse_fidelity_key("box_panda"), std::make_pair(std::string("box_panda"), 0));
  EXPECT_THROW(parse_fidelity_key("box_panda@x"), ConfigError);
  EXPECT_THROW(parse_fidelity_key("box_panda@"), ConfigError);
}

class NsgaSeeds : public ::testing::TestWithParam<unsigned> {};

TEST_P(NsgaSeeds, FindsTheFewestBitsConfigurationWithNoDrop) {
  FunctionEvaluator f(20, interacting);
  EvaluationCache cache({}, {});
  CachedEvaluator ev(f, cache, "synthetic");
  NsgaOptions nsga;
  nsga.evaluations = 400;
  nsga.population = 20;
  nsga.seed = GetParam();
  const EnvSearch r = search_environment(ev, nsga, false, tensor_traffic(motion::PlannerOptions{}, 59));
  ASSERT_TRUE(r.complete);
  EXPECT_EQ(r.baseline.successes, 20);
  const std::array<int, 5> phase1 = {8, 4, 4, 5, 6};
  for (size_t t = 0; t < 5; ++t) EXPECT_EQ(r.phase1.tensors[t].width, phase1[t]);
  EXPECT_DOUBLE_EQ(r.phase2.space_before, 4084101.0);
  EXPECT_DOUBLE_EQ(r.phase2.space_after, 15.0 * 21 * 21 * 20 * 18);  // >= 8, >= 4, >= 4, >= 5, >= 6 bits
  EXPECT_EQ(r.phase2.generations, 19);
  EXPECT_EQ(total_bits(r.best), 29) << genome_key(r.best);
  EXPECT_EQ(interacting(r.best), 20);
  EXPECT_GE(width_of(r.best, Tensor::kOutSpheres) + width_of(r.best, Tensor::kOutVec), 14);
  // The sanity configuration (E2M1 out_spheres) drops; the front runs from narrow
  // configurations with a drop to the answer, which has none.
  EXPECT_GT(success_drop(r.sanity, r.baseline), 0);
  ASSERT_FALSE(r.pareto.empty());
  EXPECT_EQ(success_drop(r.pareto.back().second, r.baseline), 0);
  EXPECT_EQ(total_bits(r.pareto.back().first), 29);
  for (size_t i = 1; i < r.pareto.size(); ++i) {
    EXPECT_GT(total_bits(r.pareto[i].first), total_bits(r.pareto[i - 1].first));
    EXPECT_LT(success_drop(r.pareto[i].second, r.baseline), success_drop(r.pareto[i - 1].second, r.baseline));
  }
  EXPECT_EQ(r.new_evaluations, f.calls());
}

INSTANTIATE_TEST_SUITE_P(Seeds, NsgaSeeds, ::testing::Values(1u, 2u, 3u, 4u, 5u));

// A tensor no narrow width serves leaves phase 1 one format, FP32: NSGA-II keeps it fixed
// instead of failing on a bound range of zero (pagmo refuses one).
TEST(FormatSearch, ATensorThatNeedsFp32StaysFixedThroughNsga) {
  FunctionEvaluator f(20, [](const Genome& g) {
    return width_of(g, Tensor::kOutSpheres) == 32 && width_of(g, Tensor::kOutVec) >= 6 ? 20 : 10;
  });
  EvaluationCache cache({}, {});
  CachedEvaluator ev(f, cache, "synthetic");
  NsgaOptions nsga;
  nsga.evaluations = 40;
  nsga.population = 8;
  const EnvSearch r = search_environment(ev, nsga, false, tensor_traffic(motion::PlannerOptions{}, 59));
  ASSERT_TRUE(r.complete);
  EXPECT_EQ(r.phase1.tensors[static_cast<int>(Tensor::kOutSpheres)].width, 32);
  EXPECT_EQ(r.phase2.allowed[static_cast<int>(Tensor::kOutSpheres)].size(), 1u);
  EXPECT_EQ(width_of(r.best, Tensor::kOutSpheres), 32);
  for (const Genome& g : r.phase2.final_population) EXPECT_EQ(width_of(g, Tensor::kOutSpheres), 32);
  EXPECT_EQ(success_drop(ev.evaluate(r.best), r.baseline), 0);
}

TEST(FormatSearch, ResumesFromTheStateFileWithZeroNewEvaluations) {
  const auto state = temp_file("resume.json");
  const nlohmann::json settings = {{"problems", 20}};
  NsgaOptions nsga;
  nsga.evaluations = 120;
  nsga.population = 20;
  const TensorTraffic tt = tensor_traffic(motion::PlannerOptions{}, 59);
  EnvSearch first;
  {
    FunctionEvaluator f(20, interacting);
    EvaluationCache cache(state, settings);
    CachedEvaluator ev(f, cache, "synthetic");
    first = search_environment(ev, nsga, false, tt);
    ASSERT_TRUE(first.complete);
    EXPECT_GT(f.calls(), 20);
  }
  FunctionEvaluator f(20, interacting);
  EvaluationCache cache(state, settings);
  CachedEvaluator ev(f, cache, "synthetic");
  const EnvSearch again = search_environment(ev, nsga, false, tt);
  EXPECT_EQ(f.calls(), 0);
  EXPECT_EQ(again.new_evaluations, 0);
  EXPECT_EQ(again.cached_evaluations, first.new_evaluations);
  EXPECT_EQ(again.best, first.best);
  EXPECT_EQ(again.evaluations.size(), first.evaluations.size());
  std::filesystem::remove(state);
}

TEST(FormatSearch, ALargerBudgetReplaysTheSmallerOneAndContinues) {
  EvaluationCache cache({}, {});
  const TensorTraffic tt = tensor_traffic(motion::PlannerOptions{}, 59);
  NsgaOptions nsga;
  nsga.population = 20;
  nsga.evaluations = 100;
  FunctionEvaluator f(20, interacting);
  CachedEvaluator small(f, cache, "synthetic");
  const EnvSearch first = search_environment(small, nsga, false, tt);
  nsga.evaluations = 200;
  FunctionEvaluator g(20, interacting);
  CachedEvaluator large(g, cache, "synthetic");
  const EnvSearch second = search_environment(large, nsga, false, tt);
  // Every configuration of the smaller run is asked for again (the same generations), then more.
  EXPECT_EQ(second.cached_evaluations, first.new_evaluations);
  EXPECT_GT(second.new_evaluations, 0);
  for (const auto& [genome, e] : first.evaluations) EXPECT_TRUE(large.seen().count(genome)) << genome_key(genome);
}

TEST(FormatSearch, AStopLosesNoFinishedEvaluation) {
  const auto state = temp_file("stop.json");
  NsgaOptions nsga;
  nsga.evaluations = 60;
  nsga.population = 20;
  const TensorTraffic tt = tensor_traffic(motion::PlannerOptions{}, 59);
  int total = 0;
  {
    FunctionEvaluator f(20, interacting);
    EvaluationCache cache({}, {});
    CachedEvaluator ev(f, cache, "synthetic");
    ASSERT_TRUE(search_environment(ev, nsga, false, tt).complete);
    total = f.calls();
  }
  int before_stop = 0;
  {
    FunctionEvaluator f(20, interacting);
    EvaluationCache cache(state, {});
    CachedEvaluator ev(f, cache, "synthetic", [&] { return f.calls() >= 17; });
    const EnvSearch r = search_environment(ev, nsga, false, tt);
    EXPECT_FALSE(r.complete);
    EXPECT_NE(r.stopped.find("not evaluated"), std::string::npos) << r.stopped;
    before_stop = f.calls();
    EXPECT_EQ(before_stop, 17);
  }
  FunctionEvaluator f(20, interacting);
  EvaluationCache cache(state, {});
  EXPECT_EQ(cache.size("synthetic"), 17u);
  CachedEvaluator ev(f, cache, "synthetic");
  EXPECT_TRUE(search_environment(ev, nsga, false, tt).complete);
  EXPECT_EQ(f.calls(), total - before_stop);
  std::filesystem::remove(state);
}

void expect_state_error(const std::string& text, const std::string& expected, const nlohmann::json& settings = {}) {
  const auto path = temp_file("bad.json");
  std::ofstream(path) << text;
  try {
    EvaluationCache cache(path, settings);
    ADD_FAILURE() << "no error for " << text;
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(path.string()), std::string::npos) << msg;
    EXPECT_NE(msg.find(expected), std::string::npos) << msg;
  }
  std::filesystem::remove(path);
}

TEST(FormatSearch, BadStateFilesNameTheFileAndField) {
  expect_state_error("{not json", "malformed JSON at byte");
  expect_state_error(R"({"schema": 1, "schema": 2})", "key 'schema' appears twice");
  expect_state_error(R"({"schema":"other","settings":{},"environments":{}})", "field schema");
  expect_state_error(R"({"schema":"vapr.search-state/1","settings":{"problems":5},"environments":{}})",
                     "field settings.problems", {{"problems", 20}});
  expect_state_error(R"({"schema":"vapr.search-state/1","settings":{},"environments":{"e":{"evaluations":[)"
                     R"({"config":"E8M23,E8M23,E8M23,E8M23,E8M23","successes":-1,"problems":20,"seconds":1}]}}})",
                     "field environments.e.evaluations[0].successes");
  expect_state_error(R"({"schema":"vapr.search-state/1","settings":{},"environments":{"e":{"evaluations":[)"
                     R"({"config":"E8M23,E9M9,E8M23,E8M23,E8M23","successes":1,"problems":20,"seconds":1}]}}})",
                     "evaluations[0].config");
  expect_state_error(R"({"schema":"vapr.search-state/1","settings":{},"environments":{"e":{"evaluations":[)"
                     R"({"config":"E8M23,E8M23,E8M23,E8M23,E8M23","successes":1,"problems":20}]}}})",
                     "evaluations[0].seconds missing");
  expect_state_error(R"({"schema":"vapr.search-state/1","settings":{},"environments":{"e":{"evaluations":[],)"
                     R"("runs":[{"new":3,"evaluation_s":-1,"device":"cpu","workers":1}]}}})",
                     "field environments.e.runs[0].evaluation_s");
  expect_state_error(R"({"schema":"vapr.search-state/1","settings":{},"environments":{"e":{"evaluations":[],)"
                     R"("runs":[{"new":3,"evaluation_s":1,"workers":1}]}}})",
                     "field environments.e.runs[0].device missing");
}

TEST(FormatSearch, RunRecordsSurviveTheStateFile) {
  const auto state = temp_file("runs.json");
  {
    EvaluationCache cache(state, {});
    cache.store("e", fp32_genome(), Evaluation{20, 20, 1.5});
    cache.add_run("e", RunRecord{10, 2.0, "cuda:test", 8});
    cache.add_run("e", RunRecord{30, 4.0, "cuda:test", 8});
  }
  const EvaluationCache loaded(state, {});
  const std::vector<RunRecord> runs = loaded.runs("e");
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[1].new_evaluations, 30);
  EXPECT_EQ(runs[1].device, "cuda:test");
  EXPECT_EQ(runs[1].workers, 8);
  EXPECT_DOUBLE_EQ(evaluations_per_second(runs), 40 / 6.0);
  EXPECT_DOUBLE_EQ(evaluations_per_second({}), 0.0);
  EXPECT_TRUE(loaded.runs("other").empty());
  std::filesystem::remove(state);
}

TEST(FormatSearch, BadOptionsAreConfigErrors) {
  SearchOptions o;
  EXPECT_NO_THROW(check_search_options(o));
  o.problems = 0;
  EXPECT_THROW(check_search_options(o), ConfigError);
  o = SearchOptions{};
  o.nsga.evaluations = 0;
  EXPECT_THROW(check_search_options(o), ConfigError);
  o = SearchOptions{};
  o.nsga.population = 10;  // not a multiple of 4
  EXPECT_THROW(check_search_options(o), ConfigError);
  o = SearchOptions{};
  o.time_limit_s = std::nan("");
  EXPECT_THROW(check_search_options(o), ConfigError);
}

TEST(FormatSearch, BestConfigurationYamlIsAPrecisionConfig) {
  Genome g = fp32_genome();
  g[0] = find_format("E4M3");
  g[1] = find_format("E2M1");
  g[2] = find_format("E5M10");
  g[3] = find_format("E3M2");
  const std::string yaml = precision_yaml(g, "search-test", "a test");
  const core::PrecisionConfig c = core::parse_precision_config(yaml, core::ConfigSyntax::kYaml, "test");
  EXPECT_EQ(c.name, "search-test");
  for (size_t t = 0; t < 5; ++t) EXPECT_EQ(c.formats[t], core::kCatalog[g[t]].format) << t;
}

}  // namespace
}  // namespace vapr::planner::search
