#pragma once
// The machine's own wake-up latency, measured during a real-time launch
// (`sbw launch --wakeup-probe`): one thread of the launcher per CPU, pinned
// to it, SCHED_FIFO 99 where allowed (root) so that the loop's own threads
// cannot delay it - only the kernel and the hypervisor can; SCHED_OTHER
// otherwise, and then the loop's load is in its figures too. Each sleeps to
// the same absolute times 1 ms apart (clock_nanosleep on CLOCK_MONOTONIC, as
// cyclictest does) and counts the wake-ups later than 500 us. After a stall
// it does not skip the periods it slept through: each is a late wake-up, as
// in cyclictest, so its share is comparable with cyclictest's and with the
// loop's deadline misses. One thread per CPU because a loop whose processes
// run on every CPU is held up by a stall of any of them: the periods in
// which some CPU's thread woke late are the loop's floor, and each late
// wake-up is kept (time, CPU, how late) so that scripts/attribute_misses.py
// can match the loop's misses (run/miss_log.h) to them. It costs a wake-up
// a millisecond per CPU on the host, which is why it is asked for.

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace sbw {

// How a probe's figures were measured: "SCHED_FIFO 99" or "SCHED_OTHER" (WakeupProbe::fifo()).
inline const char* wakeup_probe_policy(bool fifo) { return fifo ? "SCHED_FIFO 99" : "SCHED_OTHER"; }

struct WakeupCounts {
  int64_t wakeups = 0;
  int64_t late = 0;         // later than the threshold
  int64_t max_late_ns = 0;  // the latest of them
};

// One wake-up later than WakeupProbe::kLateNs.
struct LateWakeup {
  int cpu = -1;              // -1: the thread was not pinned
  int64_t scheduled_ns = 0;  // when it was due, CLOCK_MONOTONIC
  int64_t late_ns = 0;
};

// The probe's figures over a span of its periods (WakeupProbe::between).
struct WakeupSpan {
  int64_t periods = 0;                     // due in the span, for each thread
  int64_t periods_with_a_late_wakeup = 0;  // ... in which at least one CPU's thread woke late
  struct Cpu {
    int cpu = -1;
    int64_t late = 0, max_late_ns = 0;
  };
  std::vector<Cpu> per_cpu;
  std::vector<LateWakeup> late;  // the span's late wake-ups
};

// The CPUs the calling thread may run on (sched_getaffinity): a probe's CPUs.
std::vector<int> allowed_cpus();

// Writes `late` as CSV: "cpu,scheduled_ns,late_us", one line per late wake-up.
// Throws std::runtime_error naming the file on a write error.
void write_late_wakeups(const std::string& path, const std::vector<LateWakeup>& late);

class WakeupProbe {
 public:
  static constexpr int64_t kPeriodNs = 1000000;
  static constexpr int64_t kLateNs = 500000;
  // Starts one thread per CPU in `cpus`, each pinned to its CPU (none: one
  // thread, not pinned); `fifo`: at SCHED_FIFO 99 if the kernel allows it.
  explicit WakeupProbe(bool fifo, std::vector<int> cpus = {});
  ~WakeupProbe();  // stops it
  WakeupProbe(const WakeupProbe&) = delete;
  WakeupProbe& operator=(const WakeupProbe&) = delete;
  // The counts of all its threads since the last take() (or the start).
  WakeupCounts take();
  // The counts of all its threads since the start.
  WakeupCounts total() const;
  // Whether every thread runs at SCHED_FIFO 99 (known once they have started: waits for that).
  bool fifo() const;
  // Stops the threads; then between() may be read. Each thread has then
  // counted one wake-up for every period due before the stop (those it
  // had not woken for yet, late ones), and none after: total().wakeups is
  // the number of threads times the periods due from the first to the stop.
  void stop();
  int64_t stopped_at_ns() const { return stop_ns_.load(); }  // 0 before stop()
  int64_t first_due_ns() const { return first_ns_; }
  std::size_t threads() const { return threads_.size(); }
  // The figures of the periods due in [from_ns, to_ns) of CLOCK_MONOTONIC (after stop()).
  WakeupSpan between(int64_t from_ns, int64_t to_ns) const;
  static int64_t now_ns();  // CLOCK_MONOTONIC, the probe's clock

 private:
  struct Thread;
  void loop(Thread& t);
  const bool want_fifo_;
  const int64_t first_ns_;       // every thread's first wake-up is due then: their periods line up
  std::atomic<int> started_{0};  // threads that have set their policy
  std::atomic<bool> all_fifo_{true};
  std::atomic<int64_t> stop_ns_{0};                             // when stop() was asked (CLOCK_MONOTONIC), 0 before
  std::atomic<int64_t> wakeups_{0}, late_{0}, max_late_ns_{0};  // since the start, all threads
  WakeupCounts taken_;                                          // total() at the last take()
  std::atomic<int64_t> max_since_take_ns_{0};
  std::vector<std::unique_ptr<Thread>> threads_;
};

}  // namespace sbw
