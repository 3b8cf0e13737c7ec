// Atomic output files: write to a temporary beside the target, then rename over it, so that
// a failed or interrupted run never leaves a half-written result or loses an earlier one.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vapr {

/// Writes `content` to `path` atomically (creating parent folders); throws vapr::Error.
void write_file_atomically(const std::filesystem::path& path, std::string_view content);

/// Writes a report of several files that share a folder with others (`prefix.md`, `.json`,
/// `.csv`): every file is written and synced under its temporary name first, and only when all
/// of them are complete are they renamed into place, one after another. A failure or a kill
/// while writing leaves every earlier file as it was; only the renames (no writing) follow.
void write_files_atomically(const std::vector<std::pair<std::filesystem::path, std::string>>& files);

/// Deletes the temporaries `path.tmp.<pid>` (files or folders) that a killed run left beside
/// `path` (those whose process no longer exists); returns how many. A live run's are left alone.
int remove_stale_temporaries(const std::filesystem::path& path);

/// Writes a report folder whole or not at all: `write` fills a sibling temporary folder
/// (`dir.tmp.<pid>`), which then takes `dir`'s place in one atomic exchange (renameat2), and the
/// earlier folder is removed. A run that fails or is killed leaves the earlier `dir` as it was;
/// its temporary is removed by the next run. Throws vapr::Error.
void write_directory_atomically(const std::filesystem::path& dir,
                                const std::function<void(const std::filesystem::path& temporary)>& write);

/// An exclusive advisory lock (flock) on `path.lock`, held for the object's lifetime, so that
/// two runs never share one state file: the second gets a ConfigError naming the file instead
/// of silently overwriting the first one's results. Also removes stale temporaries of `path`.
class FileLock {
 public:
  explicit FileLock(const std::filesystem::path& path);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace vapr
