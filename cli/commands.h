// What every `vapr` subcommand shares: its registration, the command line, the repository root.
// A command's callback throws vapr::Error for anything the user got wrong; main() turns that
// into one line on stderr and a non-zero exit.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <string>

namespace vapr::cli {

/// The command line vapr was started with ("vapr plan-bench --dataset ..."), for the
/// provenance of what a command writes. Set once by main().
const std::string& command_line();
/// `word` as a POSIX shell reads it back: unchanged when plain, else single-quoted.
std::string shell_word(const std::string& word);

/// Where the repository's data (traces/, configs/, reports/) is read from by default: the
/// current directory when it is a vapr checkout (it has traces/ or configs/precision/), else the
/// source tree this binary was built from.
std::filesystem::path repo_root();

/// The command registry: each *_command.cpp registers its add function (which adds the
/// subcommand, its options and callback to the app) with VAPR_REGISTER_COMMAND at namespace
/// scope. The build decides which commands exist by compiling their files (RTL, planner,
/// search, synthesis and SystemC ones only when their tools are found); `order` fixes their
/// place in `vapr --help`, since static registration runs in no fixed order.
using AddCommand = void (*)(CLI::App& app);
struct CommandRegistration {
  CommandRegistration(int order, AddCommand add);
};
/// Adds every registered command to `app`, in ascending order.
void add_registered_commands(CLI::App& app);

#define VAPR_REGISTER_COMMAND(order, add) \
  static const ::vapr::cli::CommandRegistration vapr_command_registration_##add { order, add }

}  // namespace vapr::cli
