#pragma once
// Runs textr3mesh-cli (or any command) as a user would and captures exit code, stdout, stderr.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "../common/temp_dir.h"

namespace r3m::testing {

struct CliResult {
  int exit_code = -1;
  std::string out, err;

  /// Number of lines on stderr.
  int err_lines() const {
    int n = 0;
    for (char c : err) n += c == '\n';
    return n;
  }
};

/// Runs a shell command line, capturing its exit code, stdout and stderr.
inline CliResult run_command(const std::string& command_line) {
  std::random_device entropy;
  const auto err_path = std::filesystem::temp_directory_path() / ("r3m-cli-err-" + std::to_string(entropy()));
  const std::string command = command_line + " 2>'" + err_path.string() + "'";
  CliResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer{};
  for (std::size_t n; (n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0;) result.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.err = slurp(err_path);
  std::filesystem::remove(err_path);
  return result;
}

/// `args` is appended to the binary's path (R3M_CLI) as shell words (quote them).
inline CliResult run_cli(const std::string& args) { return run_command(std::string("'") + R3M_CLI + "' " + args); }

}  // namespace r3m::testing
