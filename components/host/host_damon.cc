#include "host/host_damon.h"

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "runtime/text_file.h"

namespace sbw {

std::vector<std::string> running_kdamonds(const std::string& admin) {
  std::vector<std::string> running;
  std::error_code ec;
  std::filesystem::directory_iterator it(admin, ec);
  if (ec) return running;
  for (const auto& entry : it) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || !std::all_of(name.begin(), name.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;  // nr_kdamonds, and anything else that is not a kdamond's directory
    const std::string state = entry.path().string() + "/state";
    const std::optional<std::string> text = read_text_file(state);
    if (text && text->rfind("on", 0) == 0) running.push_back(state);
  }
  std::sort(running.begin(), running.end());
  return running;
}

std::string damon_warning(const std::vector<std::string>& running) {
  if (running.empty()) return "";
  return fmt::format(
      "the host's DAMON is on ({}): on the project's VMs it slowed the loop's CPU while it ran on the other "
      "and the loop missed 4-8x as often; for real-time runs switch it off as root (echo off > each state "
      "file above) - docs/benchmarks/distributed-experiments.md, \"DAMON's sampling slows the other CPU\"",
      fmt::join(running, ", "));
}

}  // namespace sbw
