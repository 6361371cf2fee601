#pragma once
// Runs an external program (no shell) and collects what it printed. Used for
// the `openssl` steps of `sbw security init` and for diagnosing a refused
// identity; nothing on a run's step path calls it.

#include <string>
#include <vector>

namespace sbw {

struct CommandResult {
  int exit_code = -1;  // -1: could not start or killed by a signal
  std::string output;  // stdout and stderr, interleaved
};

// argv[0] is looked up in PATH. Optional `input` is written to its stdin.
CommandResult run_command(const std::vector<std::string>& argv, const std::string& input = "");

}  // namespace sbw
