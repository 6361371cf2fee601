#include "host/host_cpu_timeline.h"

#include <fmt/format.h>

#include <stdexcept>

namespace sbw {
namespace {

std::string share(const std::optional<HostCpuShares>& s, double HostCpuShares::*which) {
  return s ? fmt::format("{:.2f}", (*s).*which) : "nan";
}

}  // namespace

HostCpuTimeline::HostCpuTimeline(const std::string& path, bool probe_columns, const HostSnapshot& first)
    : out_(path, std::ios::trunc), probe_columns_(probe_columns), start_(first.at) {
  out_ << "seconds,busy_percent,idle_percent,steal_percent,deadline_misses,kernel_threads_ms"
       << (probe_columns_ ? ",probe_wakeups,probe_late_wakeups,probe_max_late_us" : "") << ",tick_ns\n"
       << std::flush;
  if (!out_) throw std::runtime_error("cannot write " + path);
}

void HostCpuTimeline::write_row(const HostSnapshot& from, const HostSnapshot& to, int64_t deadline_misses,
                                double kernel_threads_seconds) {
  // Without /proc/stat, or no tick between the readings (a last row of a few
  // milliseconds), the shares are "nan"; the other columns are there.
  const std::optional<HostCpuShares> s = host_cpu_between(from.cpu, to.cpu);
  std::string probe_columns;
  if (probe_columns_) {
    const WakeupCounts& w = to.probe_since_last;
    probe_columns = fmt::format(",{},{},{:.1f}", w.wakeups, w.late, 1e-3 * static_cast<double>(w.max_late_ns));
  }
  out_ << fmt::format("{:.3f},{},{},{},{},{:.3f}{},{}\n", std::chrono::duration<double>(to.at - start_).count(),
                      share(s, &HostCpuShares::busy_percent), share(s, &HostCpuShares::idle_percent),
                      share(s, &HostCpuShares::steal_percent), deadline_misses, 1e3 * kernel_threads_seconds,
                      probe_columns, to.at_ns)
       << std::flush;
}

}  // namespace sbw
