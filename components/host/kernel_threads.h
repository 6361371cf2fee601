#pragma once
// The CPU time the kernel's own threads (kthreadd's children: kworkers,
// ksoftirqd, rcu, kdamond, ...) took while a run ran, exact to the
// nanosecond from /proc/PID/schedstat. A kernel thread on a kernel without
// preemption (PREEMPT_NONE, as on the project's test VMs) is not preempted
// by a woken user thread - not even a SCHED_FIFO one - until it yields: a
// run of kdamond.0 (DAMON's memory monitor) held a CPU for milliseconds
// while the chain's next hop waited on it (docs/benchmarks/distributed-experiments.md, "The
// kernel's share"). The summary reports the threads that ran most.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace sbw {

// One kernel thread's "NAME" (its comm: a kworker's names the workqueue it
// runs now), when it started (clock ticks after boot: a pid reused by a
// new thread has another), and its time on a CPU since.
struct KernelThreadTime {
  std::string name;
  int64_t start_ticks = 0;
  int64_t run_ns = 0;
};

// From the texts of /proc/PID/stat and /proc/PID/schedstat: the thread, if
// its parent is kthreadd (pid 2) or it is kthreadd; nullopt otherwise or if
// either text is malformed.
std::optional<KernelThreadTime> parse_kernel_thread(const std::string& stat, const std::string& schedstat);

// Every kernel thread now, by pid (empty where /proc cannot be read). Reads
// two files of every process - some milliseconds of CPU - once a second in
// a real-time launch's host_cpu.csv.
std::map<int, KernelThreadTime> read_kernel_threads(const std::string& proc = "/proc");

// CPU time of kernel threads between two readings, by their name in the
// second (threads of one name summed; a thread that started in between
// counts from its start).
struct KernelThreadsCpu {
  double seconds = 0;                                   // all of them
  std::vector<std::pair<std::string, double>> by_name;  // seconds, most first
};
KernelThreadsCpu kernel_threads_between(const std::map<int, KernelThreadTime>& before,
                                        const std::map<int, KernelThreadTime>& after);

// "kernel threads ran 46.1 ms of CPU in 10.2 s (kdamond.0 44.0 ms, ...)": the three that ran most.
std::string kernel_threads_line(const KernelThreadsCpu& cpu, double over_seconds);

}  // namespace sbw
