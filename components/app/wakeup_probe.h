#pragma once
// The machine's own wake-up latency, measured during a real-time launch
// (`sbw launch --wakeup-probe`): one thread of the launcher, SCHED_FIFO 99
// where allowed (root) so that the loop's own threads cannot delay it - only
// the kernel and the hypervisor can; SCHED_OTHER otherwise, and then the
// loop's load is in its figures too - sleeps to absolute times 1 ms apart
// (clock_nanosleep on CLOCK_MONOTONIC, as cyclictest does) and counts the
// wake-ups later than 500 us. After a stall it does not skip the periods it
// slept through: each is a late wake-up, as in cyclictest, so its share is
// comparable with cyclictest's and with the loop's deadline misses. It runs
// in the same seconds as the loop, so host_cpu.csv can say which of the
// loop's misses fell in seconds in which the machine itself woke a thread
// late (app/host_cpu_timeline.h, scripts/bench_distributed.py). It costs a
// wake-up a millisecond on the host, which is why it is asked for.

#include <atomic>
#include <cstdint>
#include <thread>

namespace sbw {

// How a probe's figures were measured: "SCHED_FIFO 99" or "SCHED_OTHER" (WakeupProbe::fifo()).
inline const char* wakeup_probe_policy(bool fifo) { return fifo ? "SCHED_FIFO 99" : "SCHED_OTHER"; }

struct WakeupCounts {
  int64_t wakeups = 0;
  int64_t late = 0;         // later than the threshold
  int64_t max_late_ns = 0;  // the latest of them
};

class WakeupProbe {
 public:
  static constexpr int64_t kPeriodNs = 1000000;
  static constexpr int64_t kLateNs = 500000;
  // Starts the thread; `fifo`: at SCHED_FIFO 99 if the kernel allows it.
  explicit WakeupProbe(bool fifo);
  ~WakeupProbe();  // stops it
  WakeupProbe(const WakeupProbe&) = delete;
  WakeupProbe& operator=(const WakeupProbe&) = delete;
  // The counts since the last take() (or the start).
  WakeupCounts take();
  // The counts since the start.
  WakeupCounts total() const;
  // Whether the thread runs at SCHED_FIFO 99 (known once it has started: waits for that).
  bool fifo() const;

 private:
  void loop();
  const bool want_fifo_;
  std::atomic<int> fifo_{-1};  // -1 until the thread has tried
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> wakeups_{0}, late_{0}, max_late_ns_{0};  // since the start
  WakeupCounts taken_;  // total() at the last take()
  std::atomic<int64_t> max_since_take_ns_{0};
  std::thread thread_;
};

}  // namespace sbw
