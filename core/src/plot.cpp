// One gnuplot runner for every report (plot.h).
#include "vapr/core/plot.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdlib>
#include <string_view>

namespace vapr {

namespace fs = std::filesystem;

std::string find_gnuplot() {
  const char* path = std::getenv("PATH");
  if (!path) return "";
  std::string_view rest(path);
  while (!rest.empty()) {
    const size_t colon = rest.find(':');
    const std::string_view dir = rest.substr(0, colon);
    rest = colon == std::string_view::npos ? std::string_view() : rest.substr(colon + 1);
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / "gnuplot";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

std::string gnuplot_output(const std::string& image) {
  return fmt::format("if (!exists(\"outfile\")) outfile = '{}'\nset output outfile\n", image);
}

bool run_gnuplot(const fs::path& dir, const std::string& gnuplot, const std::string& name, const std::string& ext) {
  if (gnuplot.empty()) return false;
  const std::string image = name + "." + ext, temporary = image + ".tmp";
  const fs::path log = dir / (name + ".gnuplot.log");
  // Single quotes around every path: names come from the caller, never from the shell.
  const std::string cmd = fmt::format("cd '{}' && '{}' -e \"outfile='{}'\" '{}.gp' > '{}' 2>&1", dir.string(), gnuplot,
                                      temporary, name, log.filename().string());
  std::error_code ec;
  if (std::system(cmd.c_str()) != 0 || !fs::exists(dir / temporary)) {
    fs::remove(dir / temporary, ec);
    return false;
  }
  fs::rename(dir / temporary, dir / image, ec);
  if (ec) return false;
  fs::remove(log, ec);
  return true;
}

}  // namespace vapr
