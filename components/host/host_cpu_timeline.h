#pragma once
// A real-time launch's record, second by second, of this host's CPU shares
// (host_cpu.h) beside the run's deadline misses so far: DIR/host_cpu.csv,
// "seconds,busy_percent,idle_percent,steal_percent,deadline_misses,kernel_threads_ms,tick_ns"
// (seconds since the launch's first reading; the shares over the interval
// since the row before; the misses of every component in the processes'
// status files, which are up to a second old; the CPU milliseconds the
// kernel's own threads took over that interval, kernel_threads.h; tick_ns:
// the row's reading on CLOCK_MONOTONIC, the miss log's clock). With it a
// reader can tell whether the misses fell in the seconds the hypervisor took
// the CPUs (scripts/bench_distributed.py). With a wakeup probe (`sbw launch
// --wakeup-probe`, wakeup_probe.h) three more columns before tick_ns,
// "probe_wakeups,probe_late_wakeups,probe_max_late_us": the machine's own
// wake-ups over the interval, those later than 500 us and the latest.
// Each row is flushed: a killed launch keeps the rows up to then. The rows
// are differences of consecutive readings (host_snapshot.h), and the last
// one ends with the launch's last reading: they add up to summary.json's
// figures. A share is "nan" where no CPU tick passed in the interval (a
// last row of a few milliseconds) or /proc/stat cannot be read.

#include <cstdint>
#include <fstream>
#include <string>

#include "host/host_snapshot.h"

namespace sbw {

class HostCpuTimeline {
 public:
  // Creates (truncates) `path` and writes the header; throws if it cannot.
  HostCpuTimeline(const std::string& path, bool probe_columns, const HostSnapshot& first);
  // The row for the interval from `from` to `to` (`to` holds the probe's counts of it).
  void write_row(const HostSnapshot& from, const HostSnapshot& to, int64_t deadline_misses,
                 double kernel_threads_seconds);

 private:
  std::ofstream out_;
  const bool probe_columns_;
  const std::chrono::steady_clock::time_point start_;
};

}  // namespace sbw
