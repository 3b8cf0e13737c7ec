// write_file_atomically; see atomic_file.h.
#include "vapr/core/atomic_file.h"

#include <fmt/format.h>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "vapr/core/error.h"

namespace vapr {

namespace {

// Writes `content` to `path`.tmp.<pid> and syncs it; returns that name. Throws vapr::Error.
std::filesystem::path write_temporary(const std::filesystem::path& path, std::string_view content) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  const std::filesystem::path temp = path.string() + fmt::format(".tmp.{}", ::getpid());
  std::FILE* file = std::fopen(temp.c_str(), "wb");
  if (!file) throw Error(fmt::format("{}: cannot write: {}", temp.string(), std::strerror(errno)));
  const bool written = std::fwrite(content.data(), 1, content.size(), file) == content.size();
  const bool flushed = std::fflush(file) == 0 && ::fsync(::fileno(file)) == 0;
  const bool closed = std::fclose(file) == 0;
  if (!written || !flushed || !closed) {
    std::remove(temp.c_str());
    throw Error(fmt::format("{}: write failed", temp.string()));
  }
  return temp;
}

void rename_into_place(const std::filesystem::path& temp, const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    std::remove(temp.c_str());
    throw Error(fmt::format("{}: cannot rename into place: {}", path.string(), ec.message()));
  }
}

}  // namespace

void write_file_atomically(const std::filesystem::path& path, std::string_view content) {
  rename_into_place(write_temporary(path, content), path);
}

void write_files_atomically(const std::vector<std::pair<std::filesystem::path, std::string>>& files) {
  std::vector<std::filesystem::path> temps;
  try {
    for (const auto& [path, content] : files) temps.push_back(write_temporary(path, content));
  } catch (...) {
    for (const auto& t : temps) std::remove(t.c_str());
    throw;
  }
  for (size_t i = 0; i < files.size(); ++i) rename_into_place(temps[i], files[i].first);
}

int remove_stale_temporaries(const std::filesystem::path& path) {
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  const std::string prefix = path.filename().string() + ".tmp.";
  std::error_code ec;
  int removed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string pid_text = name.substr(prefix.size());
    if (pid_text.empty() || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::strtol(pid_text.c_str(), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code remove_ec;
      if (std::filesystem::remove_all(entry.path(), remove_ec) > 0) ++removed;
    }
  }
  return removed;
}

void write_directory_atomically(const std::filesystem::path& dir,
                                const std::function<void(const std::filesystem::path& temporary)>& write) {
  namespace fs = std::filesystem;
  const fs::path target = dir.has_filename() ? dir : dir.parent_path();  // "out/" names "out"
  std::error_code ec;
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  remove_stale_temporaries(target);
  const fs::path temp = target.string() + fmt::format(".tmp.{}", ::getpid());
  fs::remove_all(temp, ec);
  fs::create_directories(temp, ec);
  if (ec) throw Error(fmt::format("{}: cannot create: {}", temp.string(), ec.message()));
  try {
    write(temp);
  } catch (...) {
    fs::remove_all(temp, ec);
    throw;
  }
  if (fs::exists(target) && !fs::is_directory(target)) {
    fs::remove_all(temp, ec);
    throw Error(fmt::format("{}: exists and is not a folder", target.string()));
  }
  if (!fs::exists(target)) {
    fs::rename(temp, target, ec);
    if (ec) throw Error(fmt::format("{}: cannot rename into place: {}", target.string(), ec.message()));
    return;
  }
  // Swap the two folders in one step, then remove the earlier one (now at the temporary name).
  if (::renameat2(AT_FDCWD, temp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) != 0) {
    const std::string why = std::strerror(errno);
    fs::remove_all(temp, ec);
    throw Error(fmt::format("{}: cannot replace with the new report: {}", target.string(), why));
  }
  fs::remove_all(temp, ec);
}

FileLock::FileLock(const std::filesystem::path& path) {
  std::error_code ec;
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
  const std::string lock_path = path.string() + ".lock";
  fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw ConfigError(fmt::format("{}: cannot open the lock file: {}", lock_path, std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw ConfigError(
          fmt::format("{}: another vapr run is using this state file (lock {} is held); wait for it "
                      "or give this run its own file",
                      path.string(), lock_path));
    throw ConfigError(fmt::format("{}: cannot lock: {}", lock_path, std::strerror(err)));
  }
  remove_stale_temporaries(path);
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

}  // namespace vapr
