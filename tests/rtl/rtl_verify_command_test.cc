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
  return std::filesystem::temp_directory_path() / ("vapr_rtl_verify_" + std::to_string(::getpid()) + "_" + name);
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

TEST(RtlVerifyCommand, NoMantissaFormatsRunOnTheirOwnUnitsAndSourceHash) {
  Result r = run_vapr("rtl-verify --unit fixed --format E3M0 --format E5M0:rtz");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("2 targets, 0 mismatches"), std::string::npos) << r.out;
  r = run_vapr("rtl-verify --format E3M0");  // --unit both: the configurable unit has no M = 0
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("it has no M = 0 format: use --unit fixed"), std::string::npos) << r.out;
  r = run_vapr("rtl-verify --unit fixed --format E4M0:rtz");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.out.find("vapr_verif_m0_top has no unit for it"), std::string::npos) << r.out;

  // One chunk of each: the M = 0 entry is keyed by other sources than the vapr_encode one's.
  const std::filesystem::path state = temp_path("m0_state.json");
  std::filesystem::remove(state);
  r = run_vapr("rtl-verify --exhaustive --unit fixed --format E3M0 --format e2m1fn --shard 0/4096 --state " +
               state.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  nlohmann::json j;
  std::ifstream(state) >> j;
  ASSERT_EQ(j.at("entries").size(), 2u) << j.dump();
  EXPECT_EQ(j["entries"][0]["key"], "fixed|E3M0");
  EXPECT_EQ(j["entries"][0]["inputs"].get<uint64_t>(), uint64_t{1} << 20);
  EXPECT_EQ(j["entries"][0]["mismatches"].get<uint64_t>(), 0u);
  EXPECT_NE(j["entries"][0]["rtl_sources"], j["entries"][1]["rtl_sources"]) << j.dump();
  std::filesystem::remove(state);
  std::filesystem::remove(state.string() + ".lock");
}

// FST's header block (fstapi.c): type byte 0, section length, start time, end time, all
// big-endian 64-bit.
uint64_t fst_end_time(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::array<unsigned char, 25> h{};
  in.read(reinterpret_cast<char*>(h.data()), h.size());
  if (!in || h[0] != 0) return 0;
  uint64_t end = 0;
  for (int i = 17; i < 25; ++i) end = end << 8 | h[i];
  return end;
}

TEST(RtlVerifyCommand, WaveWritesAnFstOfTheFirstConversions) {
  const std::filesystem::path wave = temp_path("wave.fst");
  std::filesystem::remove(wave);
  Result r =
      run_vapr("rtl-verify --unit multi --format e4m3fn --format e2m1fn --wave " + wave.string() + " --wave-values 8");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("16 conversions"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("0 encodes differ from vapr::core"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("gtkwave " + wave.string()), std::string::npos) << r.out;
  // Two formats x 8 inputs x (encode + decode), one step a nanosecond in picoseconds.
  EXPECT_EQ(fst_end_time(wave), 2u * 8 * 2 * 1000);
  EXPECT_FALSE(std::filesystem::exists(wave.string() + ".tmp"));
  std::filesystem::remove(wave);

  r = run_vapr("rtl-verify --unit multi --format e4m3fn --wave-values 0 --wave " + wave.string());
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_LT(r.exit_code, 128) << r.out;
  EXPECT_NE(r.out.find("--wave-values"), std::string::npos) << r.out;
  r = run_vapr("rtl-verify --unit multi --format e4m3fn --wave /nonexistent/dir/w.fst");
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_LT(r.exit_code, 128) << r.out;
  EXPECT_NE(r.out.find("cannot open waveform file '/nonexistent/dir/w.fst.tmp'"), std::string::npos) << r.out;
}

TEST(RtlVerifyCommand, ExhaustiveShardRunsAndResumes) {
  const std::filesystem::path state = temp_path("state.json");
  const std::filesystem::path report = temp_path("report");
  std::filesystem::remove(state);
  const std::string args = "rtl-verify --exhaustive --format e5m2 --shard 4095/4096 --state " + state.string() +
                           " --report " + report.string();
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

// A run on another format once kept only its own entries and deleted the first format's
// progress; a hostile state file was read as 1.8e19 inputs, or crashed on wrong JSON types.
TEST(RtlVerifyCommand, StateOfOtherFormatsIsKeptAndBadFieldsAreRefused) {
  const std::filesystem::path state = temp_path("merge_state.json");
  std::filesystem::remove(state);
  const std::string shard = " --exhaustive --shard 4095/4096 --unit fixed --state " + state.string();
  Result r = run_vapr("rtl-verify --format e2m1fn" + shard);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  r = run_vapr("rtl-verify --format e3m2fn" + shard);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  nlohmann::json j;
  std::ifstream(state) >> j;
  ASSERT_EQ(j.at("entries").size(), 2u) << j.dump();  // both formats' progress is there
  for (const nlohmann::json& e : j.at("entries")) EXPECT_EQ(e.at("inputs").get<uint64_t>(), uint64_t{1} << 20);

  nlohmann::json bad = j;
  bad["entries"][0]["inputs"] = -5;
  std::ofstream(state) << bad.dump();
  r = run_vapr("rtl-verify --format e2m1fn --format e3m2fn" + shard);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("field 'inputs' is -5 but its done_chunks hold 1048576 inputs"), std::string::npos) << r.out;

  bad = j;
  bad["entries"][0]["done_chunks"] = "all";
  std::ofstream(state) << bad.dump();
  r = run_vapr("rtl-verify --format e2m1fn --format e3m2fn" + shard);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("not a valid state file (entry '"), std::string::npos) << r.out;

  // An entry made on other RTL (or with its sources unrecorded) starts again; the other stays.
  bad = j;
  bad["entries"][0]["rtl_sources"] = "sha256:0000000000000000";
  bad["entries"][0]["done_chunks"] = nlohmann::json::array({nlohmann::json::array({0, 4096})});
  bad["entries"][0]["inputs"] = 4294967296.0;
  std::ofstream(state) << bad.dump();
  r = run_vapr("rtl-verify --format e2m1fn --format e3m2fn" + shard);
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("was checked on RTL sources sha256:0000000000000000"), std::string::npos) << r.out;
  std::ifstream(state) >> j;
  ASSERT_EQ(j.at("entries").size(), 2u) << j.dump();
  for (const nlohmann::json& e : j.at("entries")) {
    EXPECT_EQ(e.at("inputs").get<uint64_t>(), uint64_t{1} << 20) << e.dump();  // only this run's shard
    EXPECT_NE(e.at("rtl_sources").get<std::string>(), "sha256:0000000000000000");
  }

  r = run_vapr("rtl-verify --format e2m1fn --time-limit nan" + shard);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--time-limit nan: expected a finite number"), std::string::npos) << r.out;
  std::filesystem::remove(state);
  std::filesystem::remove(state.string() + ".lock");
}

}  // namespace
