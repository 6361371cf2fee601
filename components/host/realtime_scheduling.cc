#include "host/realtime_scheduling.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <utility>

namespace sbw {

ThreadScheduling scheduling_of(const Deployment& d, const std::string& process) {
  ThreadScheduling s;
  for (const ComponentSpec& c : d.components) {
    if (!process.empty() && c.process != process) continue;
    s.priority = std::max(s.priority, static_cast<int>(c.realtime.priority));
    for (int64_t cpu : c.realtime.cpus)
      if (std::find(s.cpus.begin(), s.cpus.end(), static_cast<int>(cpu)) == s.cpus.end())
        s.cpus.push_back(static_cast<int>(cpu));
    s.lock_memory |= c.realtime.lock_memory;
    s.required |= c.realtime.required;
    const int latency = static_cast<int>(c.realtime.cpu_dma_latency_us);
    if (latency >= 0 && (s.cpu_dma_latency_us < 0 || latency < s.cpu_dma_latency_us)) s.cpu_dma_latency_us = latency;
  }
  std::sort(s.cpus.begin(), s.cpus.end());
  return s;
}

std::vector<std::string> apply_scheduling(const ThreadScheduling& s, const std::string& process) {
  std::vector<std::string> refused;
  auto check = [&](int error, const std::string& what) {
    if (error == 0) return;
    const std::string line = fmt::format("'{}': {}: {}{}", process, what, std::strerror(error),
                                         error == EPERM ? " (needs CAP_SYS_NICE / CAP_IPC_LOCK, e.g. root)" : "");
    if (s.required) throw std::runtime_error("real-time scheduling refused: " + line);
    refused.push_back(line);
  };
  if (!s.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int cpu : s.cpus) CPU_SET(cpu, &set);
    check(pthread_setaffinity_np(pthread_self(), sizeof set, &set),
          fmt::format("CPU affinity {}", fmt::join(s.cpus, ",")));
  }
  if (s.priority > 0) {
    sched_param p{};
    p.sched_priority = s.priority;
    check(pthread_setschedparam(pthread_self(), SCHED_FIFO, &p), fmt::format("SCHED_FIFO priority {}", s.priority));
  }
  if (s.lock_memory) check(mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? 0 : errno, "mlockall");
  return refused;
}

CpuLatencyRequest::~CpuLatencyRequest() {
  if (fd_ >= 0) close(fd_);
}

std::string CpuLatencyRequest::hold(const ThreadScheduling& s, const std::string& process) {
  if (s.cpu_dma_latency_us < 0 || fd_ >= 0) return "";
  const char* path = "/dev/cpu_dma_latency";
  int error = 0;
  const int fd = open(path, O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    error = errno;
  } else {
    // The kernel takes a binary 32-bit value (microseconds).
    const int32_t value = s.cpu_dma_latency_us;
    if (write(fd, &value, sizeof value) != static_cast<ssize_t>(sizeof value)) {
      error = errno != 0 ? errno : EIO;
      close(fd);
    } else {
      fd_ = fd;
    }
  }
  if (error == 0) return "";
  const std::string line = fmt::format("'{}': cpu_dma_latency_us {} ({}): {}{}", process, s.cpu_dma_latency_us, path,
                                       std::strerror(error), error == EACCES || error == EPERM ? " (needs root)" : "");
  if (s.required) throw std::runtime_error("real-time scheduling refused: " + line);
  return line;
}

std::vector<std::string> apply_process_scheduling(const ThreadScheduling& s, const std::string& process,
                                                  CpuLatencyRequest& latency) {
  std::vector<std::string> refused = apply_scheduling(s, process);
  std::string latency_refused = latency.hold(s, process);
  if (!latency_refused.empty()) refused.push_back(std::move(latency_refused));
  return refused;
}

}  // namespace sbw
