// `vapr rtl-verify`: bad input gives a one-line error naming the option or file field and
// exit status 2; an exhaustive shard run checks every input of its chunks, writes its state,
// and a rerun with the same state resumes with nothing left to do.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include "tests/support/run_command.h"

namespace {

using Result = vapr::test::CommandResult;

Result run_vapr(const std::string& args) {
  return vapr::test::run_command(std::string(VAPR_CLI_PATH) + " " + args + " 2>&1");
}

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("vapr_rtl_verify_" + std::to_string(::getpid()) + "_" + name);
}

TEST(RtlVerifyCommand, RejectsBadOptionsWithAClearMessage) {
  Result r = run_vapr("rtl-verify --shard 5/2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--shard '5/2': expected i/n"), std::string::npos) << r.out;
  r = run_vapr("rtl-verify --unit gpu");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("--unit 'gpu': expected fixed, multi or both"), std::string::npos) << r.out;
  r = run_vapr("rtl-verify --format e4m3fn:sr");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("stochastic rounding"), std::string::npos) << r.out;
  r = run_vapr("rtl-verify --format e3m4:rtz --unit fixed");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("vapr_verif_fixed_top has no unit for it"), std::string::npos) << r.out;
}

TEST(RtlVerifyCommand, ExhaustiveShardRunsAndResumes) {
  const std::filesystem::path state = temp_path("state.json");
  const std::filesystem::path report = temp_path("report");
  std::filesystem::remove(state);
  const std::string args = "rtl-verify --exhaustive --format e5m2 --shard 4095/4096 --state " +
                           state.string() + " --report " + report.string();
  Result r = run_vapr(args);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::ifstream in(report.string() + ".json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j.at("results").size(), 2u);  // fixed and multi
  for (const nlohmann::json& row : j.at("results")) {
    EXPECT_EQ(row.at("inputs").get<uint64_t>(), uint64_t{1} << 20);  // the shard's one chunk
    EXPECT_EQ(row.at("mismatches").get<uint64_t>(), 0u);
    EXPECT_EQ(row.at("chunks_done").get<uint64_t>(), 1u);
  }
  r = run_vapr(args);  // resume: nothing left
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("0 (chunk, target) pairs"), std::string::npos) << r.out;
  // A state file from another shard is refused.
  r = run_vapr("rtl-verify --exhaustive --format e5m2 --shard 1/4096 --state " + state.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("field 'shard' is '4095/4096'"), std::string::npos) << r.out;
  std::filesystem::remove(state);
  std::filesystem::remove(report.string() + ".json");
  std::filesystem::remove(report.string() + ".md");
}

}  // namespace
