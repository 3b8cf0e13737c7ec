// write_file_atomically: content lands whole, and a failed write keeps the earlier file.
#include "vapr/core/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "vapr/core/error.h"

namespace vapr {
namespace {

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, WritesAndReplaces) {
  const auto dir = std::filesystem::temp_directory_path() / "vapr_atomic_test" / "sub";
  std::filesystem::remove_all(dir.parent_path());
  write_file_atomically(dir / "out.txt", "first");
  EXPECT_EQ(read(dir / "out.txt"), "first");
  write_file_atomically(dir / "out.txt", "second");
  EXPECT_EQ(read(dir / "out.txt"), "second");
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename(), "out.txt");  // no temporary left behind
}

TEST(AtomicFile, FailureKeepsTheEarlierResult) {
  const auto dir = std::filesystem::temp_directory_path() / "vapr_atomic_test2";
  std::filesystem::remove_all(dir);
  write_file_atomically(dir / "out.txt", "kept");
  // A directory in the way of the rename makes the write fail.
  std::filesystem::create_directories(dir / "blocked");
  std::filesystem::create_directories(dir / "blocked" / "inner");
  EXPECT_THROW(write_file_atomically(dir / "blocked", "lost"), Error);
  EXPECT_EQ(read(dir / "out.txt"), "kept");
}

// Two runs on one state file: the second lock is refused with the file named (two
// searches sharing one --state lost 49 of 50 evaluations). flock conflicts between two open
// file descriptions even in one process, so one process can show it.
TEST(AtomicFiles, AReportOfSeveralFilesLandsWholeOrNotAtAll) {
  const auto dir = std::filesystem::temp_directory_path() / ("vapr_atomic_group_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  write_files_atomically({{dir / "r.md", "md 1"}, {dir / "r.json", "json 1"}});
  EXPECT_EQ(read(dir / "r.md"), "md 1");
  EXPECT_EQ(read(dir / "r.json"), "json 1");
  // The third file cannot be written (its folder is a file): the first two keep run 1's content
  // although theirs were written first, and no temporary is left behind.
  std::ofstream(dir / "blocker") << "a file";
  EXPECT_THROW(
      write_files_atomically({{dir / "r.md", "md 2"}, {dir / "r.json", "json 2"}, {dir / "blocker" / "x", "x"}}),
      Error);
  EXPECT_EQ(read(dir / "r.md"), "md 1");
  EXPECT_EQ(read(dir / "r.json"), "json 1");
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
  }
  EXPECT_EQ(files, 3u);
  write_files_atomically({{dir / "r.md", "md 3"}, {dir / "r.json", "json 3"}});
  EXPECT_EQ(read(dir / "r.md"), "md 3");
  EXPECT_EQ(read(dir / "r.json"), "json 3");
  std::filesystem::remove_all(dir);
}

TEST(FileLock, SecondLockOnTheSameFileIsRefused) {
  const auto dir = std::filesystem::temp_directory_path() / ("vapr_lock_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const auto state = dir / "state.json";
  {
    const FileLock first(state);
    try {
      const FileLock second(state);
      ADD_FAILURE() << "a second lock on " << state << " was granted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("another vapr run is using this state file"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(state.string()), std::string::npos) << e.what();
    }
  }
  const FileLock again(state);  // released with the first
  std::filesystem::remove_all(dir);
}

// A killed run leaves STATE.tmp.<pid>: the next lock removes it, but never a live process's.
TEST(FileLock, RemovesTheTemporariesOfDeadRunsOnly) {
  const auto dir = std::filesystem::temp_directory_path() / ("vapr_stale_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto state = dir / "state.json";
  const auto dead = dir / "state.json.tmp.999999999";  // above any pid_max
  const auto live = dir / ("state.json.tmp." + std::to_string(::getpid()));
  const auto other = dir / "other.json.tmp.999999999";
  for (const auto& p : {dead, live, other}) std::ofstream(p) << "partial";
  { const FileLock lock(state); }
  EXPECT_FALSE(std::filesystem::exists(dead));
  EXPECT_TRUE(std::filesystem::exists(live));
  EXPECT_TRUE(std::filesystem::exists(other));
  std::filesystem::remove_all(dir);
}

// A report folder is replaced whole: a failing writer leaves the earlier folder as it was, and
// a killed run's temporary folder is removed by the next run (simulate --out once mixed
// new and old files after a kill -9).
TEST(AtomicDirectory, ReplacesWholeOrNotAtAll) {
  const auto base = std::filesystem::temp_directory_path() / ("vapr_dir_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  const auto out = base / "report";
  write_directory_atomically(out, [](const std::filesystem::path& d) {
    std::ofstream(d / "a.txt") << "first";
    std::ofstream(d / "old_only.txt") << "x";
  });
  EXPECT_EQ(read(out / "a.txt"), "first");
  EXPECT_THROW(write_directory_atomically(out,
                                          [](const std::filesystem::path& d) {
                                            std::ofstream(d / "a.txt") << "half";
                                            throw Error("killed");
                                          }),
               Error);
  EXPECT_EQ(read(out / "a.txt"), "first");
  const auto stale = base / "report.tmp.999999999";
  std::filesystem::create_directories(stale);
  std::ofstream(stale / "a.txt") << "stale";
  write_directory_atomically(out, [](const std::filesystem::path& d) { std::ofstream(d / "a.txt") << "second"; });
  EXPECT_EQ(read(out / "a.txt"), "second");
  EXPECT_FALSE(std::filesystem::exists(out / "old_only.txt"));  // the whole folder was replaced
  EXPECT_FALSE(std::filesystem::exists(stale));
  for (const auto& e : std::filesystem::directory_iterator(base)) EXPECT_EQ(e.path().filename(), "report");
  std::filesystem::remove_all(base);
}

}  // namespace
}  // namespace vapr
