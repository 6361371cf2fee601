#pragma once
// Work a launcher does while a real-time run goes on (status line, host CPU
// timeline), on a thread of its own at SCHED_IDLE: any waking thread of the
// loop preempts it at once. At the default policy this work - status files,
// /proc/stat, the kernel threads' times, milliseconds of CPU a second - ran
// in pieces that held a CPU from the loop's threads, seen in a trace as
// plant misses every second
// (docs/benchmarks/distributed-experiments.md, "What held the CPUs"). A thread of its own rather
// than the launcher's at SCHED_IDLE: the processes it starts would inherit
// that policy (SCHED_RESET_ON_FORK does not reset it), and leaving
// SCHED_IDLE again needs a privilege (RLIMIT_NICE); this thread just ends.
// Needs no privilege.

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>

namespace sbw {

class IdleTicker {
 public:
  // Calls `tick` every `period` on its thread until destroyed.
  IdleTicker(std::function<void()> tick, std::chrono::milliseconds period);
  ~IdleTicker();  // stops and joins it (a tick under way finishes first)
  IdleTicker(const IdleTicker&) = delete;
  IdleTicker& operator=(const IdleTicker&) = delete;

 private:
  void loop();
  const std::function<void()> tick_;
  const std::chrono::milliseconds period_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace sbw
