#pragma once
// What a launch measures of this machine while its processes run, behind
// one object: the share of the CPUs that was busy, idle and stolen by the
// hypervisor (host_cpu.h) and the kernel's own threads' CPU time
// (kernel_threads.h) over the run; in real time also whether the host's
// DAMON runs (host_damon.h, warned of), the machine's own wake-ups if asked
// (wakeup_probe.h) and the second-by-second timeline host_cpu.csv
// (host_cpu_timeline.h).
//
// Every figure is a difference of readings (host_snapshot.h): start() takes
// the first, tick() one a second (a row of the timeline), finish() the last
// (the last row). The summary's figures are the sums of the rows', so the
// timeline adds up to summary.json exactly.
//
// Threads: start() before tick(), tick() from one thread at a time (the
// launcher's ticker), finish() once after the last tick() has returned.

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/host_cpu_timeline.h"
#include "host/host_snapshot.h"

namespace sbw {

struct HostMeasurementOptions {
  bool realtime = false;          // DAMON, the timeline (and the probe, if asked)
  bool wakeup_probe = false;      // real time only
  std::string timeline_path;      // host_cpu.csv
  std::string late_wakeups_path;  // wakeup_probe.csv: the probe's late wake-ups
};

// The figures over the measured span (finish() fills them).
struct HostFigures {
  double seconds = 0;                                     // the span, first to last reading
  std::optional<HostCpuShares> cpu;                       // nullopt without /proc/stat
  std::optional<KernelThreadsCpu> kernel_threads;         // nullopt without /proc
  std::optional<WakeupCounts> wakeups;                    // with the probe: every CPU's, over the span
  std::optional<WakeupSpan> wakeup_span;                  // ... per CPU, and the periods late on some CPU
  bool wakeups_fifo = false;                              // ... measured at SCHED_FIFO 99
  std::optional<std::vector<std::string>> damon_running;  // real time: the kdamonds that were on
};

class HostMeasurement {
 public:
  // Real time: reads DAMON's state (a warning if on) and starts the probe.
  explicit HostMeasurement(HostMeasurementOptions options);
  ~HostMeasurement();
  HostMeasurement(const HostMeasurement&) = delete;
  HostMeasurement& operator=(const HostMeasurement&) = delete;

  void start();  // the span begins: the first reading (and the timeline's header)
  // Real time: when a second has passed since the last row, a reading and its
  // row, with the misses `misses_so_far` returns then (called only then).
  void tick(const std::function<int64_t()>& misses_so_far);
  // The span ends: stops the probe, the last reading and row; writes the
  // probe's late wake-ups. Returns the figures.
  const HostFigures& finish(const std::function<int64_t()>& misses_so_far);

  const HostFigures& figures() const { return figures_; }
  // summary.json's host_cpu, kernel_threads, wakeup_probe, host_damon (those measured).
  void add_to_summary(nlohmann::ordered_json& summary) const;

 private:
  void row(const std::function<int64_t()>& misses_so_far);

  const HostMeasurementOptions options_;
  std::optional<WakeupProbe> probe_;
  std::optional<HostCpuTimeline> timeline_;
  HostSnapshot first_, last_;
  std::chrono::steady_clock::time_point next_row_;
  std::map<std::string, double> kernel_seconds_by_name_;  // over the rows so far
  WakeupCounts probe_sum_;
  HostFigures figures_;
};

// The lines a launch prints of them: the wake-up probe's when it ran; the CPU
// shares and the kernel threads only for a real-time run that missed
// deadlines (`deadline_misses` > 0), which they may explain. "" otherwise.
std::string host_figures_text(const HostFigures& f, int64_t deadline_misses);

}  // namespace sbw
