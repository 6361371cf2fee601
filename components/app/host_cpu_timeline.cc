#include "app/host_cpu_timeline.h"

#include <fmt/format.h>

#include <stdexcept>

namespace sbw {

HostCpuTimeline::HostCpuTimeline(const std::string& path)
    : out_(path, std::ios::trunc),
      start_(std::chrono::steady_clock::now()),
      next_(start_ + std::chrono::seconds(1)),
      last_(read_host_cpu()),
      last_kernel_threads_(read_kernel_threads()) {
  out_ << "seconds,busy_percent,idle_percent,steal_percent,deadline_misses,kernel_threads_ms\n" << std::flush;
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
  if (!s) return;  // no tick passed, or no /proc/stat
  out_ << fmt::format("{:.3f},{:.2f},{:.2f},{:.2f},{},{:.3f}\n", std::chrono::duration<double>(now - start_).count(),
                      s->busy_percent, s->idle_percent, s->steal_percent, misses_so_far(), kernel_ms)
       << std::flush;
}

}  // namespace sbw
