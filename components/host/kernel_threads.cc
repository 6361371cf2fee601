#include "host/kernel_threads.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "runtime/text_file.h"

namespace sbw {
namespace {

constexpr int kKthreadd = 2;

std::string read_text(const std::string& path) { return read_text_file(path).value_or(""); }

}  // namespace

std::optional<KernelThreadTime> parse_kernel_thread(const std::string& stat, const std::string& schedstat) {
  // "PID (COMM) STATE PPID ..."; COMM may hold spaces and parentheses: it ends at the last ')'.
  const std::size_t open = stat.find('('), close = stat.rfind(')');
  if (open == std::string::npos || close == std::string::npos || close < open) return std::nullopt;
  std::istringstream rest(stat.substr(close + 1));
  std::string state, skip;
  long pid = std::strtol(stat.c_str(), nullptr, 10), ppid = -1;
  if (!(rest >> state >> ppid)) return std::nullopt;
  if (pid != kKthreadd && ppid != kKthreadd) return std::nullopt;
  // Fields 5-21 (pgrp ... itrealvalue), then 22: starttime.
  for (int field = 5; field <= 21; ++field)
    if (!(rest >> skip)) return std::nullopt;
  int64_t start_ticks = -1;
  if (!(rest >> start_ticks)) return std::nullopt;
  std::istringstream sched(schedstat);  // "RUN_NS WAIT_NS TIMESLICES"
  int64_t run_ns = -1;
  if (!(sched >> run_ns) || run_ns < 0) return std::nullopt;
  return KernelThreadTime{stat.substr(open + 1, close - open - 1), start_ticks, run_ns};
}

std::map<int, KernelThreadTime> read_kernel_threads(const std::string& proc) {
  std::map<int, KernelThreadTime> threads;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(proc, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.empty() || !std::all_of(name.begin(), name.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
    const std::string dir = entry.path().string();
    if (auto t = parse_kernel_thread(read_text(dir + "/stat"), read_text(dir + "/schedstat")))
      threads[std::atoi(name.c_str())] = std::move(*t);
  }
  return threads;
}

KernelThreadsCpu kernel_threads_between(const std::map<int, KernelThreadTime>& before,
                                        const std::map<int, KernelThreadTime>& after) {
  std::map<std::string, int64_t> ns_by_name;
  for (const auto& [pid, now] : after) {
    auto it = before.find(pid);
    // A pid reused by a thread that started in between counts from its start.
    const int64_t start = (it != before.end() && it->second.start_ticks == now.start_ticks) ? it->second.run_ns : 0;
    if (now.run_ns > start) ns_by_name[now.name] += now.run_ns - start;
  }
  KernelThreadsCpu cpu;
  for (const auto& [name, ns] : ns_by_name) {
    cpu.seconds += 1e-9 * static_cast<double>(ns);
    cpu.by_name.emplace_back(name, 1e-9 * static_cast<double>(ns));
  }
  std::sort(cpu.by_name.begin(), cpu.by_name.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second > b.second : a.first < b.first;
  });
  return cpu;
}

std::string kernel_threads_line(const KernelThreadsCpu& cpu, double over_seconds) {
  std::string top;
  for (std::size_t i = 0; i < std::min<std::size_t>(3, cpu.by_name.size()); ++i)
    top += fmt::format("{}{} {:.1f} ms", i ? ", " : "", cpu.by_name[i].first, 1e3 * cpu.by_name[i].second);
  return fmt::format("kernel threads ran {:.1f} ms of CPU in {:.1f} s{}", 1e3 * cpu.seconds, over_seconds,
                     top.empty() ? "" : " (" + top + ")");
}

}  // namespace sbw
