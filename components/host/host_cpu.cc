#include "host/host_cpu.h"

#include "runtime/text_file.h"

#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>

#include <sstream>

namespace sbw {

std::optional<HostCpuTicks> parse_proc_stat(const std::string& text) {
  std::istringstream lines(text);
  std::optional<HostCpuTicks> total;
  int cpus = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("cpu", 0) != 0) continue;
    if (line.size() > 3 && line[3] != ' ') {  // "cpu0 ...": one CPU
      ++cpus;
      continue;
    }
    std::istringstream fields(line.substr(3));
    int64_t user, nice, system, idle, iowait, irq, softirq, steal;
    if (!(fields >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal)) return std::nullopt;
    total = HostCpuTicks{user + nice + system + irq + softirq, idle + iowait, steal, 0};
  }
  if (total) total->cpus = cpus;
  return total;
}

std::optional<HostCpuTicks> read_host_cpu(const std::string& path) {
  const std::optional<std::string> text = read_text_file(path);
  if (!text) return std::nullopt;
  std::optional<HostCpuTicks> ticks = parse_proc_stat(*text);
  timespec now{};
  if (ticks && clock_gettime(CLOCK_BOOTTIME, &now) == 0)
    ticks->read_at_seconds = static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
  return ticks;
}

std::optional<HostCpuShares> host_cpu_between(const std::optional<HostCpuTicks>& before,
                                              const std::optional<HostCpuTicks>& after) {
  if (!before || !after) return std::nullopt;
  const int64_t sampled_busy = after->busy - before->busy, idle = after->idle - before->idle,
                steal = after->steal - before->steal;
  // Counters only grow; a negative difference is two different machines' (or a wrap): no figure.
  if (sampled_busy + idle + steal <= 0 || sampled_busy < 0 || idle < 0 || steal < 0) return std::nullopt;
  double busy = static_cast<double>(sampled_busy), total = busy + static_cast<double>(idle + steal);
  if (before->read_at_seconds > 0 && after->read_at_seconds > before->read_at_seconds && after->cpus > 0) {
    // The tick misses a loop in step with it; idle and steal are exact (header).
    const double elapsed =
        (after->read_at_seconds - before->read_at_seconds) * static_cast<double>(sysconf(_SC_CLK_TCK)) * after->cpus;
    total = std::max(elapsed, static_cast<double>(idle + steal));
    busy = total - static_cast<double>(idle + steal);
  }
  const double to_percent = 100.0 / total;
  return HostCpuShares{busy * to_percent, idle * to_percent, steal * to_percent, after->cpus};
}

ProcessCpu process_cpu_now() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  const auto seconds = [](const timeval& t) {
    return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
  };
  return {seconds(u.ru_utime), seconds(u.ru_stime)};
}

}  // namespace sbw
