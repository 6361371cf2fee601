#pragma once
// What this machine's CPUs did while a run ran, from the kernel's counters
// (/proc/stat, the "cpu" line, in USER_HZ ticks): the share busy, idle, and
// stolen - time a virtual CPU was ready to run but its hypervisor ran
// something else. A real-time run's deadline misses can be the run's own or
// the host's; the steal share tells them apart (docs/benchmarks/distributed-experiments.md, "The
// host's share"). Zero steal on bare metal.
//
// How exact: the kernel adds the hypervisor's own steal clock to "steal"
// (PARAVIRT_TIME_ACCOUNTING) and, with a tickless idle (NO_HZ), measures
// "idle" exactly too; but it counts user and system time by sampling at its
// tick, and a loop that wakes in step with the tick escapes the samples (on
// a KVM guest a three-process run at 1 kHz sampled as a small fraction of
// the CPU its processes took: docs/benchmarks/distributed-experiments.md, "The host's share").
// So the busy share is what the wall clock leaves: CPUs x elapsed - idle - steal.
// The CPU time of a process is exact (process_cpu_now below).

#include <cstdint>
#include <optional>
#include <string>

namespace sbw {

// Cumulative ticks since boot, summed over the CPUs.
struct HostCpuTicks {
  int64_t busy = 0;  // user + nice + system + irq + softirq (guest time is inside user)
  int64_t idle = 0;  // idle + iowait
  int64_t steal = 0;
  int cpus = 0;                // the "cpuN" lines
  double read_at_seconds = 0;  // CLOCK_BOOTTIME of the reading (0: unknown, e.g. parsed text)
};

// The counters in the text of /proc/stat; nullopt if it has no "cpu" line
// with at least the eight fields up to steal.
std::optional<HostCpuTicks> parse_proc_stat(const std::string& text);
// The counters now (nullopt where /proc/stat cannot be read: not Linux).
std::optional<HostCpuTicks> read_host_cpu(const std::string& path = "/proc/stat");

// Shares of the CPU time between two readings, in percent (sum 100): busy is
// the elapsed time of every CPU less idle and steal when both readings have
// their time, else the sampled busy ticks.
struct HostCpuShares {
  double busy_percent = 0, idle_percent = 0, steal_percent = 0;
  int cpus = 0;
};
// nullopt if either reading is missing or no tick passed between them.
std::optional<HostCpuShares> host_cpu_between(const std::optional<HostCpuTicks>& before,
                                              const std::optional<HostCpuTicks>& after);

// This process's own CPU time so far, every thread's (getrusage): exact,
// and without the time the hypervisor stole.
struct ProcessCpu {
  double user_seconds = 0, system_seconds = 0;
  ProcessCpu operator-(const ProcessCpu& earlier) const {
    return {user_seconds - earlier.user_seconds, system_seconds - earlier.system_seconds};
  }
};
ProcessCpu process_cpu_now();

}  // namespace sbw
