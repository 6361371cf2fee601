#pragma once
// Real-time scheduling of the threads that run a process's steps, from its
// components' `realtime:` settings (runtime/realtime.h): SCHED_FIFO at
// `priority`, CPU affinity `cpus`, and mlockall for `lock_memory`. Applied
// in mode realtime after the transport and the components are built, to
// the loop thread, and by each receive thread the first time it delivers a
// sample (dds.step_on_receive: it may then run steps) - so the other threads
// they started (DDS event and discovery threads, the recorder's writer) keep the
// default policy and do not inherit FIFO: priorities are designed per
// thread, not inherited by every thread of the process (`chrt -f 50` on a
// whole launch made it worse: docs/benchmarks/distributed-experiments.md, "Priorities where the steps run").
//
// Needs CAP_SYS_NICE (FIFO, affinity outside the allowed set) and
// CAP_IPC_LOCK or a large RLIMIT_MEMLOCK (mlockall); root has both. Without
// the privilege: a warning, or an error if `required`.
//
// And for the whole host while the process runs: `cpu_dma_latency_us`, a
// PM QoS request (CpuLatencyRequest) - the kernel keeps every CPU's exit
// from idle within it; 0 makes an idle CPU poll rather than halt, which on
// a KVM guest cut a pipe round trip by most of its time
// (docs/benchmarks/distributed-experiments.md, "Idle CPUs that halt").

#include <string>
#include <vector>

#include "deployment/deployment.h"

namespace sbw {

struct ThreadScheduling {
  int priority = 0;       // SCHED_FIFO 1-99; 0: leave the policy alone
  std::vector<int> cpus;  // empty: leave the affinity alone
  bool lock_memory = false;
  bool required = false;
  int cpu_dma_latency_us = -1;  // -1: no request; else the smallest of the process's components
  bool any() const { return priority > 0 || !cpus.empty() || lock_memory; }
};

// What the components of `process` ask for (all components if process is
// "": one process): the highest priority, the union of CPUs, any lock/required.
ThreadScheduling scheduling_of(const Deployment& d, const std::string& process);

// Applies `s` to the calling thread (and mlockall to the process). Returns
// one line per setting refused (for a warning); throws std::runtime_error
// naming the process, the setting and the errno text if `s.required`.
std::vector<std::string> apply_scheduling(const ThreadScheduling& s, const std::string& process);

// A PM QoS request on /dev/cpu_dma_latency: held while the file is open, so
// the kernel drops it when the object goes or the process dies, however.
class CpuLatencyRequest {
 public:
  CpuLatencyRequest() = default;
  ~CpuLatencyRequest();
  CpuLatencyRequest(const CpuLatencyRequest&) = delete;
  CpuLatencyRequest& operator=(const CpuLatencyRequest&) = delete;
  // Requests s.cpu_dma_latency_us (nothing if -1). Returns "" or why it was
  // refused (for a warning); throws std::runtime_error if s.required.
  std::string hold(const ThreadScheduling& s, const std::string& process);
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

// The loop thread's apply_scheduling, then the process's PM QoS request,
// which `latency` holds from then on: the refusals of both (or throws, as they do).
std::vector<std::string> apply_process_scheduling(const ThreadScheduling& s, const std::string& process,
                                                  CpuLatencyRequest& latency);

}  // namespace sbw
