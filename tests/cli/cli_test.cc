// The `vapr` binary as a user runs it: outputs of good commands, and a table of bad inputs
// that must each give one clear line on stderr and a non-zero exit, never a crash.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "vapr/core/catalog.h"
#include "vapr/core/convert.h"
#include "vapr/core/pack.h"

#include "tests/support/run_command.h"

namespace {

using vapr::test::CommandResult;

CommandResult run(const std::string& args) {
  return vapr::test::run_command(std::string(VAPR_BINARY) + " " + args + " 2>&1");
}

TEST(Cli, FormatsListsPresetsAndCatalog) {
  const CommandResult r = run("formats");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("e4m3fn"), std::string::npos);
  EXPECT_NE(r.out.find("E8M23"), std::string::npos);
  const CommandResult j = run("formats --json");
  ASSERT_EQ(j.exit_code, 0);
  const auto parsed = nlohmann::json::parse(j.out);
  EXPECT_EQ(parsed.size(), 8u + 21u);
  EXPECT_EQ(parsed[0]["max_finite"].get<double>(), 448.0);
}

TEST(Cli, ConvertPrintsBitsAndJson) {
  const CommandResult r = run("convert --format e4m3fn 1.0 0x3fc00000 -2.5 inf nan");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("code 0x38"), std::string::npos) << r.out;
  const CommandResult j = run("convert --format e4m3fn --json 448 500");
  ASSERT_EQ(j.exit_code, 0) << j.out;
  const auto first = nlohmann::json::parse(j.out.substr(0, j.out.find('\n')));
  EXPECT_EQ(first["input_bits"], "0x43e00000");
  EXPECT_EQ(first["code"], "0x7e");
  EXPECT_EQ(first["decoded_bits"], "0x43e00000");
  const CommandResult sr = run("convert --format fp16 --rounding sr --random 0x60000000 --json 1.0006103515625");
  EXPECT_NE(sr.out.find("\"code\":\"0x3c01\""), std::string::npos) << sr.out;
}

TEST(Cli, EncodeFileMatchesTheLibraryAndRejectsTruncatedInput) {
  const std::string dir = ::testing::TempDir();
  const std::vector<float> values = {0.1f, -3.0f, 1e9f, 0.0f, -0.0f, 7.0f, 1e-30f};
  std::ofstream(dir + "/in.f32", std::ios::binary)
      .write(reinterpret_cast<const char*>(values.data()), static_cast<std::streamsize>(values.size() * 4));
  const CommandResult r = run("encode-file --format E3M2 --packed " + dir + "/in.f32 " + dir + "/out.bin");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  std::vector<uint32_t> words(2);
  std::ifstream(dir + "/out.bin", std::ios::binary).read(reinterpret_cast<char*>(words.data()), 8);
  std::vector<uint32_t> expected(2);
  vapr::core::encode_packed(values.data(), values.size(), vapr::core::kE3M2Fn, nullptr, expected.data());
  EXPECT_EQ(words, expected);
  std::ofstream(dir + "/short.f32", std::ios::binary) << "abcdef";
  const CommandResult bad = run("encode-file --format E3M2 " + dir + "/short.f32 " + dir + "/x.bin");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("6 bytes is not a whole number of 32-bit words"), std::string::npos) << bad.out;
  const CommandResult sr = run("encode-file --format E3M2:sr " + dir + "/in.f32 " + dir + "/x.bin");
  EXPECT_NE(sr.out.find("pass --random-file"), std::string::npos) << sr.out;
}

struct BadCall {
  const char* args;
  const char* message_part;
};
void PrintTo(const BadCall& b, std::ostream* os) { *os << b.args; }
class CliBadInput : public ::testing::TestWithParam<BadCall> {};

TEST_P(CliBadInput, FailsCleanly) {
  const CommandResult r = run(GetParam().args);
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_LT(r.exit_code, 128) << "crashed: " << r.out;
  EXPECT_NE(r.out.find(GetParam().message_part), std::string::npos) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    Table, CliBadInput,
    ::testing::Values(
        BadCall{"convert --format fp7 1.0", "unknown format name 'fp7'"},
        BadCall{"convert --format E9M2 1.0", "E = 9 is outside 1..8"},
        BadCall{"convert --format e4m3fn abc", "value 'abc': not a number"},
        BadCall{"convert --format e4m3fn 1e40", "outside the FP32 range"},
        BadCall{"convert --format e4m3fn 0x123456789", "expected a 32-bit pattern"},
        BadCall{"convert --format e4m3fn 0xZZ", "expected a 32-bit pattern"},
        BadCall{"convert --format e4m3fn --random -1 1.0", "--random"},
        BadCall{"convert --format e4m3fn --rounding up 1.0", "rounding"},
        BadCall{"convert --format e4m3fn", "values is required"},
        BadCall{"verify-formats --format e4m3fn:sr", "stochastic rounding is verified"},
        BadCall{"verify-formats --threads 0 --format e2m1fn", "--threads 0: expected a whole number in [1, 1024]"},
        // Each of these once crashed, hung or ran on a silently wrong setting.
        BadCall{"verify-formats --exhaustive --threads 1000000000 --format e2m1fn",
                "--threads 1000000000: expected a whole number in [1, 1024]"},
        BadCall{"verify-formats --threads 1.5 --format e2m1fn", "--threads 1.5: expected a whole number"},
        BadCall{"simulate --out ''", "--out: expected a path, got an empty string"},
        BadCall{"validate-model --proxy /nonexistent", "--proxy /nonexistent: no proxy_measured.json there"},
        BadCall{"validate-model --ncu /nonexistent", "--ncu /nonexistent: not a folder"},
        BadCall{"validate-model --memory-terms l2", "--memory-terms l2: expected dram"},
        BadCall{"simulate --memory-terms dram+sm", "--memory-terms dram+sm: expected dram"},
        BadCall{"simulate --batch-traces /nonexistent", "--batch-traces /nonexistent: no such file or folder"},
        BadCall{"simulate --launch-fit /nonexistent.json", "/nonexistent.json"}, BadCall{"frobnicate", "subcommand"}));

#if VAPR_WITH_SIM
INSTANTIATE_TEST_SUITE_P(
    Sim, CliBadInput,
    ::testing::Values(BadCall{"sim --placement sm --sm-ops-per-value nan --elements 16",
                              "--sm-ops-per-value nan: expected a finite number in [0, 1000]"},
                      BadCall{"sim --placement sm --sm-ops-per-value 1e300 --elements 16",
                              "--sm-ops-per-value 1e300: expected a finite number in [0, 1000]"},
                      BadCall{"sim --placement sm --sm-ops-per-value -5 --elements 16",
                              "--sm-ops-per-value -5: expected a finite number in [0, 1000]"},
                      BadCall{"sim --elements 0", "--elements 0: expected a whole number in [1, 4294967296]"},
                      BadCall{"sim --placement none --wave /tmp/vapr_none.fst",
                              "sim --wave: only --placement lsu has converter slices to trace"},
                      BadCall{"sim --sweep catalog --wave /tmp/vapr_sweep.fst", "--wave records one run"},
                      BadCall{"sim --wave /tmp/vapr_zero.fst --wave-cycles 0",
                              "--wave-cycles 0: expected a whole number in [1, 100000000]"},
                      BadCall{"sim --elements 64 --wave /nonexistent/dir/x.fst", "cannot write the waveform"},
                      BadCall{"sim --block nvfp5", "sim --block 'nvfp5': the block units are mxfp8e4m3"},
                      BadCall{"sim --block mxfp4 --blocks 0", "--blocks 0: expected a whole number in [1, 1048576]"},
                      BadCall{"sim --block mxfp4 --sweep catalog", "--block does not combine with --sweep"}));
#endif

#if VAPR_WITH_PLANNER
INSTANTIATE_TEST_SUITE_P(
    PlanBench, CliBadInput,
    ::testing::Values(BadCall{"plan-bench --dataset x.json --sphere-buffer nan",
                              "--sphere-buffer nan: expected a finite number"},
                      BadCall{"plan-bench --dataset x.json --to-iterations -5",
                              "--to-iterations -5: expected a whole number in [1, 100000]"},
                      BadCall{"plan-bench --dataset x.json --ik-seeds 1e9", "--ik-seeds 1e9: expected a whole number"},
                      BadCall{"plan-bench --dataset x.json --checks none", "--checks: none not in {quantized,fp32}"},
                      BadCall{"plan-bench --dataset x.json --problems 4294967297",
                              "--problems 4294967297: expected a whole number in [0, 1000000]"}));
#endif

#if VAPR_WITH_SEARCH
INSTANTIATE_TEST_SUITE_P(
    Search, CliBadInput,
    ::testing::Values(
        BadCall{"search --problems 4294967297", "--problems 4294967297: expected a whole number in [1, 10000000]"},
        BadCall{"search --workers 1000000000", "--workers 1000000000: expected a whole number in [1, 256]"},
        BadCall{"search --seed 4294967296", "--seed 4294967296: expected a whole number in [0, 4294967295]"},
        BadCall{"search --evals 1e3", "--evals 1e3: expected a whole number"},
        BadCall{"search --problems 5 --confirm-problems 3", "--confirm-problems 3: must be more than --problems 5"}));
#endif

// With M = 0 the kept bit is the hidden bit; 3 is a tie between 2 (code 2) and 4.
TEST(Cli, ConvertRoundsNoMantissaTiesToTheEvenCode) {
  const CommandResult r = run("convert --format E2M0 --json 3");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("\"code\":\"0x2\""), std::string::npos) << r.out;
}

// A leading zero is not octal: --random 01000000000 is one billion (0x3b9aca00).
TEST(Cli, ConvertReadsRandomWordsAsDecimalOrHex) {
  const CommandResult dec = run("convert --format fp16 --rounding sr --random 01000000000 --json 1.0006103515625");
  const CommandResult hex = run("convert --format fp16 --rounding sr --random 0x3b9aca00 --json 1.0006103515625");
  ASSERT_EQ(dec.exit_code, 0) << dec.out;
  EXPECT_EQ(dec.out, hex.out);
}

TEST(Cli, DecodeRejectsCodesWiderThanTheFormat) {
  const std::string dir = ::testing::TempDir();
  const std::vector<uint32_t> codes = {0x1u, 0x100u};
  std::ofstream(dir + "/codes.u32", std::ios::binary)
      .write(reinterpret_cast<const char*>(codes.data()), static_cast<std::streamsize>(codes.size() * 4));
  const CommandResult r = run("encode-file --format E3M2 --decode " + dir + "/codes.u32 " + dir + "/out.f32");
  EXPECT_NE(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("word 1 is 0x100, not a 6-bit code of E3M2"), std::string::npos) << r.out;
}

// `trace compare` tells the same plan traced twice (here through a gzip copy, as measured
// traces are committed) from another plan, and a cut .gz is an error, not a short trace.
TEST(Cli, TraceCompareTellsTheSameWorkFromOtherWork) {
  const std::string traces = std::string(VAPR_SOURCE_DIR) + "/traces/h100/";
  const std::string box = traces + "box_panda_default_fp32.trace.json",
                    gz = ::testing::TempDir() + "/box.trace.json.gz";
  ASSERT_EQ(std::system(("gzip -c " + box + " > " + gz).c_str()), 0);
  const CommandResult same = run("trace compare " + box + " " + gz);
  EXPECT_EQ(same.exit_code, 0) << same.out;
  EXPECT_EQ(same.out.rfind("same work: ", 0), 0u) << same.out;
  const CommandResult other = run("trace compare " + box + " " + traces + "cage_panda_default_fp32.trace.json");
  EXPECT_EQ(other.exit_code, 1) << other.out;
  EXPECT_EQ(other.out.rfind("different work: step ", 0), 0u) << other.out;
  std::filesystem::resize_file(gz, std::filesystem::file_size(gz) / 2);
  const CommandResult cut = run("trace validate " + gz);
  EXPECT_EQ(cut.exit_code, 2) << cut.out;
  EXPECT_NE(cut.out.find(gz + ": gzip read failed"), std::string::npos) << cut.out;
}

}  // namespace
