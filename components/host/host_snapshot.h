#pragma once
// One reading of this machine's counters at one moment: its CPUs' ticks
// (host_cpu.h), every kernel thread's CPU time (kernel_threads.h) and what
// the wake-up probe counted since the reading before (wakeup_probe.h). A
// launch's figures are differences of such readings (host_measurement.h).

#include <chrono>
#include <cstdint>
#include <map>
#include <optional>

#include "host/host_cpu.h"
#include "host/kernel_threads.h"
#include "host/wakeup_probe.h"

namespace sbw {

struct HostSnapshot {
  std::chrono::steady_clock::time_point at;
  int64_t at_ns = 0;  // the same moment on CLOCK_MONOTONIC, the probe's and the miss log's clock
  std::optional<HostCpuTicks> cpu;
  std::map<int, KernelThreadTime> kernel_threads;
  WakeupCounts probe_since_last;  // the probe's counts since the reading before (zero without one)
};

// Reads the counters now; takes the probe's counts since its last take() (`probe` may be null).
HostSnapshot take_host_snapshot(WakeupProbe* probe);

}  // namespace sbw
