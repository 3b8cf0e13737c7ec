// vapr: the command-line entry point. Subcommands live in cli/*_command.cpp.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <algorithm>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "cli/commands.h"
#include "cli/options.h"
#include "vapr/core/error.h"

namespace vapr::cli {
namespace {
std::string g_command_line;
}
const std::string& command_line() { return g_command_line; }

std::string shell_word(const std::string& word) {
  const bool plain = !word.empty() && word.find_first_not_of(
                                          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789_-+=/.,:@%") == std::string::npos;
  if (plain) return word;
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::filesystem::path repo_root() {
  const std::filesystem::path cwd = std::filesystem::current_path();
  if (std::filesystem::is_directory(cwd / "traces") || std::filesystem::is_directory(cwd / "configs" / "precision"))
    return cwd;
  return VAPR_SOURCE_DIR;
}
std::filesystem::path default_output_dir(const std::string& name) { return repo_root() / "build" / "reports" / name; }

namespace {
std::vector<std::pair<int, AddCommand>>& registry() {
  static std::vector<std::pair<int, AddCommand>> commands;  // built before main, read after
  return commands;
}
}  // namespace

CommandRegistration::CommandRegistration(int order, AddCommand add) { registry().emplace_back(order, add); }

void add_registered_commands(CLI::App& app) {
  std::vector<std::pair<int, AddCommand>> commands = registry();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [order, add] : commands) add(app);
}
}  // namespace vapr::cli

int main(int argc, char** argv) {
  // The one record of what was run, for every report: argv, each word quoted for a POSIX
  // shell where it needs it, so the line can be pasted back.
  vapr::cli::g_command_line = "vapr";
  for (int i = 1; i < argc; ++i) vapr::cli::g_command_line += " " + vapr::cli::shell_word(argv[i]);
  CLI::App app{
      "vapr: what would hardware FP32<->FPn converters (FP4..FP10) buy a GPU motion planner, "
      "and what would they cost?"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "vapr 0.1.0");
  vapr::cli::add_registered_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const vapr::Error& e) {
    std::fflush(stdout);
    fmt::print(stderr, "vapr: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fflush(stdout);
    fmt::print(stderr, "vapr: internal error: {}\n", e.what());
    return 3;
  }
  return 0;
}
