// Option helpers shared by the commands: every number a user types goes through the one
// validated reader (vapr/core/number.h), so a bad value is an error naming the option, never
// a silently cut, wrapped or NaN setting.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <filesystem>
#include <string>

#include "vapr/core/error.h"
#include "vapr/core/number.h"

namespace vapr::cli {

/// The name an error message uses: the long form of "-j,--threads".
inline std::string option_label(const std::string& names) { return names.substr(names.rfind(',') + 1); }

/// --NAME N: a whole number in [lo, hi] stored into *target (any integral type that holds the
/// range). Errors are vapr::ConfigError: "--NAME TEXT: expected a whole number in [lo, hi]".
template <class T>
CLI::Option* add_whole_option(CLI::App* cmd, const std::string& name, T* target, int64_t lo, int64_t hi,
                              const std::string& description) {
  return cmd
      ->add_option_function<std::string>(
          name,
          [label = option_label(name), target, lo, hi](const std::string& text) {
            *target = static_cast<T>(parse_whole(label, text, lo, hi));
          },
          description + " [" + std::to_string(lo) + ".." + std::to_string(hi) + "]")
      ->type_name("N");
}

/// --NAME X: a finite number in [lo, hi] stored into *target (float or double).
template <class T>
CLI::Option* add_finite_option(CLI::App* cmd, const std::string& name, T* target, double lo, double hi,
                               const std::string& description) {
  return cmd
      ->add_option_function<std::string>(
          name,
          [label = option_label(name), target, lo, hi](const std::string& text) {
            *target = static_cast<T>(parse_finite(label, text, lo, hi));
          },
          description)
      ->type_name("X");
}

/// --NAME PATH: a file or folder; an empty path is an error ("--out ''" would otherwise mean
/// "the default" or the current folder, and write where the user did not ask).
inline CLI::Option* add_path_option(CLI::App* cmd, const std::string& name, std::string* target,
                                    const std::string& description) {
  return cmd
      ->add_option_function<std::string>(
          name,
          [label = option_label(name), target](const std::string& text) {
            if (text.empty()) throw ConfigError(label + ": expected a path, got an empty string");
            *target = text;
          },
          description)
      ->type_name("PATH");
}

/// Where a command writes when --out is not given: build/reports/NAME under the repository
/// root, never a committed folder (regenerating a committed report is asked for with --out).
std::filesystem::path default_output_dir(const std::string& name);

/// Bounds of the planner settings that plan-bench and search both take: one place, so the two
/// commands accept the same values.
namespace planner_limits {
inline constexpr int64_t kIkSeeds = 200000, kToSeeds = 10000, kIterations = 100000, kAttempts = 1000;
inline constexpr double kSphereBufferM = 0.1;  ///< the validator's and checks' buffer, in [-0.1, 0.1] m
}  // namespace planner_limits

/// -j,--threads N: worker threads in [1, kMaxThreads].
inline CLI::Option* add_threads_option(CLI::App* cmd, int* target, const std::string& description) {
  return add_whole_option(cmd, "-j,--threads", target, 1, kMaxThreads,
                          description + " (default " + std::to_string(*target) + ")");
}

}  // namespace vapr::cli
