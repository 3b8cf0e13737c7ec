// plan-bench's shards (what MPI ranks plan, BenchOptions::shard_*): every problem planned by
// exactly one shard, and the shards' reports, sent as text and merged in any order, are the
// report of one process planning everything, but for times. Runs without MPI, so the
// sanitizer suite checks the merge too.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "vapr/planner/motion/plan_bench.h"
#include "vapr/core/data_dir.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/core/precision_config.h"

namespace vapr::planner::motion {
namespace {

BenchOptions small_bench() {
  BenchOptions o;
  o.dataset = vapr::data_dir() / "mbm" / "mb_set.json";
  o.envs = {"box_panda", "bookshelf_small_panda"};
  o.problems = 2;
  o.planner.ik_iterations = 20;
  o.planner.to_iterations = 20;
  o.planner.max_attempts = 1;
  o.ik_seeds_override = 16;
  o.to_seeds_override = 2;
  o.progress = false;
  BenchRun fp32, e5m2;
  e5m2.precision_name = "fake:e5m2";
  e5m2.precision = core::uniform_precision(core::parse_format("e5m2"), "fake:e5m2");
  o.runs = {fp32, e5m2};
  return o;
}

// Everything a report says but its times.
void expect_same_but_times(const BenchReport& a, const BenchReport& b) {
  ASSERT_EQ(a.records.size(), b.records.size());
  for (size_t i = 0; i < a.records.size(); ++i) {
    const ProblemRecord &x = a.records[i], &y = b.records[i];
    EXPECT_EQ(x.run + x.set + std::to_string(x.index), y.run + y.set + std::to_string(y.index)) << i;
    EXPECT_EQ(x.success, y.success) << i;
    EXPECT_EQ(x.success_no_rule, y.success_no_rule) << i;
    EXPECT_EQ(x.planned, y.planned) << i;
    EXPECT_EQ(x.reason, y.reason) << i;
    EXPECT_EQ(x.attempts, y.attempts) << i;
    EXPECT_EQ(x.seed_kind, y.seed_kind) << i;
    EXPECT_EQ(x.path_length, y.path_length) << i;
    EXPECT_EQ(x.motion_time, y.motion_time) << i;
    EXPECT_EQ(x.position_error, y.position_error) << i;
    EXPECT_EQ(x.ik.accepted, y.ik.accepted) << i;
    EXPECT_EQ(x.ik.best_position_error, y.ik.best_position_error) << i;
    EXPECT_EQ(x.ik.best_free_position_error, y.ik.best_free_position_error) << i;
  }
  ASSERT_EQ(a.summaries.size(), b.summaries.size());
  for (size_t i = 0; i < a.summaries.size(); ++i) {
    EXPECT_EQ(a.summaries[i].run + " " + a.summaries[i].set, b.summaries[i].run + " " + b.summaries[i].set);
    EXPECT_EQ(a.summaries[i].problems, b.summaries[i].problems);
    EXPECT_EQ(a.summaries[i].success, b.summaries[i].success);
    EXPECT_EQ(a.summaries[i].attempts_mean, b.summaries[i].attempts_mean);
    EXPECT_EQ(a.summaries[i].path_length_mean, b.summaries[i].path_length_mean);
  }
  ASSERT_EQ(a.profiles.size(), b.profiles.size());
  for (size_t r = 0; r < a.profiles.size(); ++r) {
    EXPECT_EQ(a.profiles[r].first, b.profiles[r].first);
    ASSERT_EQ(a.profiles[r].second.size(), b.profiles[r].second.size());
    for (const auto& [phase, st] : a.profiles[r].second) {
      const PhaseStat& other = b.profiles[r].second.at(phase);
      EXPECT_EQ(st.count, other.count) << phase;
      for (const auto& [kernel, k] : st.kernels) EXPECT_EQ(k.calls, other.kernels.at(kernel).calls) << kernel;
    }
  }
  std::vector<std::string> wa, wb;
  for (const auto& w : a.warm_up_ms) wa.push_back(w.first);
  for (const auto& w : b.warm_up_ms) wb.push_back(w.first);
  EXPECT_EQ(wa, wb);
}

TEST(PlanBenchShards, MergedShardsAreTheReportOfOneProcess) {
  BenchOptions o = small_bench();
  const BenchReport whole = run_plan_bench(o);
  ASSERT_EQ(whole.records.size(), 8u);  // 2 runs x 2 environments x 2 problems
  int successes = 0;
  for (const ProblemRecord& r : whole.records) successes += r.success;
  EXPECT_GT(successes, 0) << "a benchmark that plans nothing compares little";

  // Three shards of eight problems (3, 3, 2), through text, merged last shard first.
  std::vector<BenchReport> shards;
  size_t planned = 0;
  o.shard_count = 3;
  for (int i = 2; i >= 0; --i) {
    o.shard_index = i;
    const BenchReport shard = run_plan_bench(o);
    planned += shard.records.size();
    for (size_t p : shard.positions) EXPECT_EQ(p % 3, static_cast<size_t>(i));
    const std::string text = encode_bench_shard(shard);
    shards.push_back(decode_bench_shard(text));
    EXPECT_EQ(encode_bench_shard(shards.back()), text);  // exact, infinities included
  }
  EXPECT_EQ(planned, 8u);
  const BenchReport merged = merge_bench_shards(shards, o);
  EXPECT_EQ(merged.ranks, 3);
  EXPECT_EQ(merged.positions, (std::vector<size_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  expect_same_but_times(merged, whole);

  // Shards that overlap or do not belong together are refused.
  std::vector<BenchReport> twice = {shards[0], shards[0], shards[1], shards[2]};
  try {
    merge_bench_shards(twice, o);
    ADD_FAILURE() << "overlapping shards merged";
  } catch (const vapr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("two ranks planned problem"), std::string::npos) << e.what();
  }
  BenchReport stranger = shards[0];
  stranger.envs = {"box_panda"};
  EXPECT_THROW(merge_bench_shards({stranger, shards[1]}, o), vapr::Error);
  try {
    decode_bench_shard("{\"backend\": 1}");
    ADD_FAILURE() << "a malformed shard decoded";
  } catch (const vapr::Error& e) {
    EXPECT_NE(std::string(e.what()).find("a rank's report is malformed"), std::string::npos) << e.what();
  }
}

TEST(PlanBenchShards, BadShardsAreConfigErrors) {
  BenchOptions o = small_bench();
  o.shard_count = 3;
  o.shard_index = 3;
  try {
    run_plan_bench(o);
    ADD_FAILURE() << "shard 3 of 3 ran";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "plan-bench: shard 3 of 3 does not exist");
  }
  o.shard_index = 0;
  o.trace_dir = "traces_of_a_shard";
  try {
    run_plan_bench(o);
    ADD_FAILURE() << "a shard captured traces";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("--trace-dir captures one trace per run and environment in one process"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace vapr::planner::motion
