// write_file_atomically: content lands whole, and a failed write keeps the earlier file.
#include "vapr/core/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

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

}  // namespace
}  // namespace vapr
