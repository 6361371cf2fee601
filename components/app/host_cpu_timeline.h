#pragma once
// A real-time launch's record, second by second, of this host's CPU shares
// (app/host_cpu.h) beside the run's deadline misses so far:
// DIR/host_cpu.csv,
// "seconds,busy_percent,idle_percent,steal_percent,deadline_misses,kernel_threads_ms"
// (seconds since the launch; the shares over the second before; the misses
// of every component in the processes' status files, app/live_status.h,
// which are up to a second old; the CPU milliseconds the kernel's own
// threads took over the second before, app/kernel_threads.h). With it a reader can tell whether the
// misses fell in the seconds the hypervisor took the CPUs
// (scripts/bench_distributed.py). With a wakeup probe (`sbw launch
// --wakeup-probe`, app/wakeup_probe.h) three more columns,
// "probe_wakeups,probe_late_wakeups,probe_max_late_us": the machine's own
// wake-ups over the second before, those later than 500 us and the latest -
// whether the machine itself woke a thread late in the seconds of the
// misses. Each row is flushed: a killed launch keeps the rows up to then.

#include <chrono>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <string>

#include "app/host_cpu.h"
#include "app/kernel_threads.h"
#include "app/wakeup_probe.h"

namespace sbw {

class HostCpuTimeline {
 public:
  // Creates (truncates) `path` and writes the header; throws if it cannot.
  // `probe` (or nullptr) must outlive this.
  explicit HostCpuTimeline(const std::string& path, WakeupProbe* probe = nullptr);
  // Call often; when a second has passed since the last row, writes one,
  // with the misses `misses_so_far` returns then (called only then).
  void tick(const std::function<int64_t()>& misses_so_far);

 private:
  std::ofstream out_;
  WakeupProbe* probe_;
  const std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point next_;
  std::optional<HostCpuTicks> last_;
  std::map<int, KernelThreadTime> last_kernel_threads_;
};

}  // namespace sbw
