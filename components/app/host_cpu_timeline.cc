#include "app/host_cpu_timeline.h"

#include <fmt/format.h>

#include <stdexcept>
#include <string>

#include "runtime/transport.h"  // steady_ns

namespace sbw {

HostCpuTimeline::HostCpuTimeline(const std::string& path, WakeupProbe* probe)
    : out_(path, std::ios::trunc),
      probe_(probe),
      start_(std::chrono::steady_clock::now()),
      next_(start_ + std::chrono::seconds(1)),
      last_(read_host_cpu()),
      last_kernel_threads_(read_kernel_threads()) {
  out_ << "seconds,busy_percent,idle_percent,steal_percent,deadline_misses,kernel_threads_ms"
       << (probe_ ? ",probe_wakeups,probe_late_wakeups,probe_max_late_us" : "") << ",tick_ns\n"
       << std::flush;
  if (probe_) probe_->take();  // its rows count from here
  if (!out_) throw std::runtime_error("cannot write " + path);
}

void HostCpuTimeline::tick(const std::function<int64_t()>& misses_so_far) {
  const auto now = std::chrono::steady_clock::now();
  if (now < next_) return;
  next_ += std::chrono::seconds(1);
  if (next_ <= now) next_ = now + std::chrono::seconds(1);  // the launcher was held up: no catch-up rows
  const std::optional<HostCpuTicks> cpu = read_host_cpu();
  const std::optional<HostCpuShares> s = host_cpu_between(last_, cpu);
  last_ = cpu;
  std::map<int, KernelThreadTime> kernel_threads = read_kernel_threads();
  const double kernel_ms = 1e3 * kernel_threads_between(last_kernel_threads_, kernel_threads).seconds;
  last_kernel_threads_ = std::move(kernel_threads);
  std::string probe_columns;
  if (probe_) {  // taken every second, row or not: a row covers the second before it
    const WakeupCounts w = probe_->take();
    probe_columns = fmt::format(",{},{},{:.1f}", w.wakeups, w.late, 1e-3 * static_cast<double>(w.max_late_ns));
  }
  if (!s) return;  // no tick passed, or no /proc/stat
  // tick_ns: when this work began, on the miss log's clock - a miss that follows it can be matched to it.
  out_ << fmt::format("{:.3f},{:.2f},{:.2f},{:.2f},{},{:.3f}{},{}\n", std::chrono::duration<double>(now - start_).count(),
                      s->busy_percent, s->idle_percent, s->steal_percent, misses_so_far(), kernel_ms, probe_columns,
                      steady_ns(now))
       << std::flush;
}

}  // namespace sbw
