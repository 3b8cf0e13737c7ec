// Runs a shell command and collects what it printed, for the tests that drive the `vapr`
// binary the way a user does (exit status and messages included).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace vapr::test {

struct CommandResult {
  int exit_code = -1;  ///< 128 + signal when the command was killed
  std::string out;     ///< what the command line wrote to the pipe (add 2>&1 for stderr)
};

inline CommandResult run_command(const std::string& command_line) {
  CommandResult r;
  std::FILE* pipe = ::popen(command_line.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

}  // namespace vapr::test
