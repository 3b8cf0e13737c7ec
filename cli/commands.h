// Each `vapr` subcommand registers itself on the CLI11 app through one of these functions.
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

void add_formats_command(CLI::App& app);
void add_convert_command(CLI::App& app);
void add_verify_formats_command(CLI::App& app);
#if VAPR_WITH_RTL
void add_rtl_verify_command(CLI::App& app);
void add_rtl_verify_blocks_command(CLI::App& app);
void add_rtl_replay_command(CLI::App& app);
#endif
void add_encode_file_command(CLI::App& app);
void add_trace_command(CLI::App& app);
void add_simulate_command(CLI::App& app);
void add_validate_model_command(CLI::App& app);
void add_fit_launch_command(CLI::App& app);
void add_validate_slices_command(CLI::App& app);
#if VAPR_WITH_PLANNER
void add_plan_bench_command(CLI::App& app);
#endif
#if VAPR_WITH_SEARCH
void add_search_command(CLI::App& app);
void add_trade_command(CLI::App& app);
#endif
#if VAPR_WITH_SYNTH
void add_synth_command(CLI::App& app);
#endif
#if VAPR_WITH_SIM
void add_sim_command(CLI::App& app);
#endif

}  // namespace vapr::cli
