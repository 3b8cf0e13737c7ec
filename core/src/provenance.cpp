// Provenance helpers; see provenance.h.
#include "vapr/core/provenance.h"

#include <fmt/format.h>

#include <array>
#include <cstdio>
#include <cstdint>
#include <ctime>
#include <fstream>
#include <thread>

#include "vapr/core/document.h"

namespace vapr {
namespace {

std::string run_and_read(const char* command) {
  std::FILE* pipe = ::popen(command, "r");
  if (!pipe) return {};
  std::string out;
  std::array<char, 256> buffer;
  while (std::fgets(buffer.data(), buffer.size(), pipe)) out += buffer.data();
  ::pclose(pipe);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

}  // namespace

std::string cpu_description() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  std::string model = "unknown CPU";
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const size_t colon = line.find(':');
      if (colon != std::string::npos) model = line.substr(colon + 2);
      break;
    }
  }
  return fmt::format("{} ({} cores)", model, std::thread::hardware_concurrency());
}

std::string git_revision() {
  const std::string rev = run_and_read("git rev-parse --short=12 HEAD 2>/dev/null");
  if (rev.empty()) return "unknown";
  const std::string dirty = run_and_read("git status --porcelain --untracked-files=no 2>/dev/null");
  return dirty.empty() ? rev : rev + "-dirty";
}

std::string utc_timestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&now, &tm);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buffer;
}

std::string path_for_report(const std::filesystem::path& path, const std::filesystem::path& base) {
  if (base.empty() || path.empty()) return path.string();
  std::error_code ec;
  const std::filesystem::path full = std::filesystem::weakly_canonical(path, ec);
  const std::filesystem::path root = std::filesystem::weakly_canonical(base, ec);
  if (ec) return path.string();
  const std::filesystem::path rel = full.lexically_relative(root);
  if (rel.empty() || *rel.begin() == "..") return path.string();
  return rel.string();
}

uint64_t fnv1a64(std::string_view data, uint64_t seed) {
  uint64_t h = seed;
  for (unsigned char c : data) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string content_hash(const std::filesystem::path& path) {
  return fmt::format("fnv1a64:{:016x}", fnv1a64(read_text_file(path)));
}

}  // namespace vapr
