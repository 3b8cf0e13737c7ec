// verify::run_exhaustive / run_sampled with encoders made for the test: a group whose second
// output is wrong on known inputs is caught exactly there; one reference pass serves targets
// that share it; a state file resumes (a rerun does no work), keeps the entries of targets it
// does not run, and restarts an entry made on other sources; a stop request ends the run early.
#include <gtest/gtest.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include <unistd.h>

#include "vapr/core/convert.h"
#include "vapr/core/error.h"
#include "vapr/core/format_name.h"
#include "vapr/verify/exhaustive.h"

namespace vapr::verify {
namespace {

const core::FpFormat kE4M3 = core::parse_format("e4m3fn");

// Output 0: vapr::core's e4m3fn codes. Output 1: the same, except that inputs whose low 16
// bits are 0x1234 get code 0 (16 inputs a chunk).
class TwoOutputs final : public GroupEncoder {
 public:
  size_t outputs() const override { return 2; }
  void encode(const uint32_t* in, size_t n, const std::vector<uint8_t>& wanted, uint32_t* out, size_t stride) override {
    for (size_t i = 0; i < n; ++i) {
      const uint32_t code = core::fp32_to_fpn(in[i], kE4M3);
      if (wanted[0]) out[i] = code;
      if (wanted[1]) out[stride + i] = (in[i] & 0xFFFFu) == 0x1234u ? 0u : code;
    }
  }
};

std::vector<ExhaustiveTarget> two_targets(const std::string& sources = "sha256:test") {
  std::vector<ExhaustiveTarget> targets(2);
  for (size_t i = 0; i < 2; ++i) {
    targets[i].key = "out" + std::to_string(i);
    targets[i].sources = sources;
    targets[i].format = kE4M3;
    targets[i].output = i;
    targets[i].expected = oracle_encoder(kE4M3);
    targets[i].expected_key = "e4m3fn";
  }
  return targets;
}

const std::vector<GroupFactory> kGroups = {[] { return std::make_unique<TwoOutputs>(); }};

std::filesystem::path temp_state(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("vapr_exhaustive_" + std::to_string(::getpid()) + "_" + name);
}

TEST(Exhaustive, ShardCatchesExactlyTheWrongOutputsInputs) {
  std::vector<ExhaustiveTarget> targets = two_targets();
  ExhaustiveSettings s;
  s.threads = 2;
  s.shard = Shard::parse("254/1024");  // chunks 1016..1019: 1.0 up to 16
  const RunSummary run = run_exhaustive(kGroups, targets, s);
  EXPECT_EQ(run.conversions, 2 * 4 * kExhaustiveChunk);
  EXPECT_EQ(targets[0].inputs, 4 * kExhaustiveChunk);
  EXPECT_EQ(targets[0].mismatches, 0u);
  EXPECT_EQ(targets[1].mismatches, 4u * 16u);
  ASSERT_FALSE(targets[1].examples.empty());
  for (const Mismatch& m : targets[1].examples) EXPECT_EQ(m.input & 0xFFFFu, 0x1234u);
  EXPECT_EQ(std::count(targets[0].done.begin(), targets[0].done.end(), uint8_t{1}), 4);
  EXPECT_TRUE(targets[0].done[1016] && targets[0].done[1019] && !targets[0].done[1020]);
}

TEST(Exhaustive, SampledRunChecksEveryInputOnEveryTarget) {
  std::vector<ExhaustiveTarget> targets = two_targets();
  std::vector<uint32_t> inputs;
  for (uint32_t i = 0; i < 1000; ++i) inputs.push_back(0x3F800000u + i * 0x1000u);
  inputs.push_back(0x40001234u);
  const RunSummary run = run_sampled(kGroups, targets, inputs, 3);
  EXPECT_EQ(run.conversions, 2 * inputs.size());
  EXPECT_EQ(targets[0].mismatches, 0u);
  EXPECT_EQ(targets[1].mismatches, 1u);
}

TEST(Exhaustive, StateResumesKeepsOtherEntriesAndRestartsOtherSources) {
  const std::filesystem::path state = temp_state("state.json");
  std::filesystem::remove(state);
  ExhaustiveSettings s;
  s.shard = Shard::parse("4095/4096");
  s.state = state.string();
  s.state_schema = "vapr.test-state/1";
  {
    std::vector<ExhaustiveTarget> targets = two_targets();
    EXPECT_EQ(run_exhaustive(kGroups, targets, s).conversions, 2 * kExhaustiveChunk);
  }
  {  // nothing left to do
    std::vector<ExhaustiveTarget> targets = two_targets();
    EXPECT_EQ(run_exhaustive(kGroups, targets, s).conversions, 0u);
    EXPECT_EQ(targets[1].mismatches, 16u);  // carried over from the state
  }
  {  // only out1, on other sources: out1 starts again, out0's entry is kept as it was
    std::vector<ExhaustiveTarget> targets = two_targets("sha256:other");
    targets.erase(targets.begin());
    targets[0].group = 0;
    EXPECT_EQ(run_exhaustive(kGroups, targets, s).conversions, kExhaustiveChunk);
    nlohmann::json j;
    std::ifstream(state) >> j;
    ASSERT_EQ(j.at("entries").size(), 2u);
    EXPECT_EQ(j["entries"][0]["key"], "out1");
    EXPECT_EQ(j["entries"][0]["rtl_sources"], "sha256:other");
    EXPECT_EQ(j["entries"][1]["key"], "out0");
    EXPECT_EQ(j["entries"][1]["inputs"].get<uint64_t>(), kExhaustiveChunk);
  }
  {  // a state made for another shard is refused, naming the file and field
    ExhaustiveSettings other = s;
    other.shard = Shard::parse("0/4096");
    std::vector<ExhaustiveTarget> targets = two_targets();
    try {
      run_exhaustive(kGroups, targets, other);
      ADD_FAILURE() << "no error";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("field 'shard' is '4095/4096'"), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove(state);
  std::filesystem::remove(state.string() + ".lock");
}

TEST(Exhaustive, StopRequestEndsTheRunEarly) {
  std::atomic<bool> stop{true};
  std::vector<ExhaustiveTarget> targets = two_targets();
  ExhaustiveSettings s;
  s.stop = &stop;
  EXPECT_EQ(run_exhaustive(kGroups, targets, s).conversions, 0u);
  EXPECT_EQ(targets[0].inputs, 0u);
}

TEST(Exhaustive, BadShardsAreNamed) {
  for (const char* bad : {"5/2", "0/0", "1/5000", "a/b", "1/2x"}) {
    try {
      Shard::parse(bad);
      ADD_FAILURE() << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("expected i/n"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(Shard::parse("3/8").first_chunk(), 1536u);
  EXPECT_EQ(Shard::parse("3/8").chunks(), 512u);
}

}  // namespace
}  // namespace vapr::verify
