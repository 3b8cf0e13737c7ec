// `vapr search` as a user runs it: bad inputs give one clear line and a non-zero exit before
// any planning starts.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "tests/support/run_command.h"

namespace {

using vapr::test::CommandResult;

CommandResult run(const std::string& args) {
  return vapr::test::run_command(std::string(VAPR_BINARY) + " search " + args + " 2>&1");
}

struct BadCall {
  const char* args;
  const char* message_part;
};
void PrintTo(const BadCall& b, std::ostream* os) { *os << b.args; }
class SearchBadInput : public ::testing::TestWithParam<BadCall> {};

TEST_P(SearchBadInput, FailsWithAConfigError) {
  const CommandResult r = run(GetParam().args);
  EXPECT_EQ(r.exit_code, 2) << r.out;  // main()'s exit status for vapr::Error
  EXPECT_NE(r.out.find("vapr: error: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(GetParam().message_part), std::string::npos) << r.out;
}

INSTANTIATE_TEST_SUITE_P(
    Table, SearchBadInput,
    ::testing::Values(BadCall{"--env nowhere_panda", "no environment \"nowhere_panda\""},
                      BadCall{"--env box_panda --problems 0", "--problems 0: expected a whole number in [1, 10000000]"},
                      BadCall{"--env box_panda --problems=-3",
                              "--problems -3: expected a whole number in [1, 10000000]"},
                      BadCall{"--env box_panda --problems nan", "--problems nan: expected a whole number"},
                      BadCall{"--env box_panda --evals 0", "--evals 0: expected a whole number in [1, 10000000]"},
                      BadCall{"--env box_panda --evals 1.5", "--evals 1.5: expected a whole number"},
                      BadCall{"--env box_panda --time-limit nan", "--time-limit nan: expected a finite number"},
                      BadCall{"--env box_panda --sphere-buffer inf", "--sphere-buffer inf: expected a finite number"},
                      BadCall{"--env box_panda --workers 0", "--workers 0: expected a whole number in [1, 256]"},
                      BadCall{"--env box_panda --population 10", "--population 10: NSGA-II needs a multiple of 4"},
                      BadCall{"--env box_panda --evals 8", "--evals 8: at least the population (20)"}));

TEST(SearchCommand, BadStateFileNamesTheFileAndField) {
  const auto path = std::filesystem::temp_directory_path() / "vapr_search_command_bad_state.json";
  std::ofstream(path) << R"({"schema": "vapr.search-state/1", "settings": {}, "environments": []})";
  const CommandResult r = run("--env box_panda --state " + path.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("state " + path.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("field settings."), std::string::npos) << r.out;
  std::filesystem::remove(path);
}

}  // namespace
