#include "host/wakeup_probe.h"

#include <fmt/format.h>
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <set>
#include <sstream>

#include "runtime/atomic_file.h"

namespace sbw {
namespace {

int64_t monotonic_ns() {
  timespec t{};
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec;
}

void raise_to(std::atomic<int64_t>& max, int64_t value) {
  int64_t seen = max.load(std::memory_order_relaxed);
  while (value > seen && !max.compare_exchange_weak(seen, value, std::memory_order_relaxed)) {
  }
}

}  // namespace

struct WakeupProbe::Thread {
  int cpu = -1;
  std::vector<LateWakeup> late;  // its own: written by its thread only, read after the join
  std::thread thread;
};

WakeupProbe::WakeupProbe(bool fifo, std::vector<int> cpus)
    : want_fifo_(fifo), first_ns_(monotonic_ns() + 2 * kPeriodNs) {
  if (cpus.empty()) cpus.push_back(-1);  // one thread, not pinned
  for (int cpu : cpus) {
    threads_.push_back(std::make_unique<Thread>());
    threads_.back()->cpu = cpu;
    threads_.back()->late.reserve(4096);  // no allocation on a late wake-up, mostly
  }
  for (auto& t : threads_) t->thread = std::thread([this, self = t.get()] { loop(*self); });
}

bool WakeupProbe::fifo() const {
  while (started_.load() < static_cast<int>(threads_.size())) std::this_thread::yield();
  return all_fifo_.load();
}

void WakeupProbe::stop() {
  if (stop_ns_.load() == 0) stop_ns_ = monotonic_ns();
  for (auto& t : threads_)
    if (t->thread.joinable()) t->thread.join();
}

WakeupProbe::~WakeupProbe() { stop(); }

void WakeupProbe::loop(Thread& t) {
  if (t.cpu >= 0) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(t.cpu, &one);
    if (pthread_setaffinity_np(pthread_self(), sizeof one, &one) != 0) t.cpu = -1;  // not one of ours: unpinned
  }
  sched_param top{};
  top.sched_priority = sched_get_priority_max(SCHED_FIFO);
  if (!want_fifo_ || pthread_setschedparam(pthread_self(), SCHED_FIFO, &top) != 0) all_fifo_ = false;
  ++started_;
  int64_t next = first_ns_;
  for (;;) {
    if (stop_ns_.load(std::memory_order_relaxed) == 0) {
      const timespec at{static_cast<time_t>(next / 1000000000), static_cast<long>(next % 1000000000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) != 0) {
      }  // EINTR: sleep on to the same time
    }
    // Stopping: every period due before the stop is counted (those not woken for yet as late), none after.
    const int64_t stop_ns = stop_ns_.load(std::memory_order_relaxed);
    if (stop_ns != 0 && next >= stop_ns) break;
    const int64_t late_ns = std::max<int64_t>(0, monotonic_ns() - next);
    wakeups_.fetch_add(1, std::memory_order_relaxed);
    if (late_ns > kLateNs) {
      late_.fetch_add(1, std::memory_order_relaxed);
      t.late.push_back({t.cpu, next, late_ns});
    }
    raise_to(max_late_ns_, late_ns);
    raise_to(max_since_take_ns_, late_ns);
    next += kPeriodNs;  // not from now: the periods slept through are wake-ups too, each late
  }
}

std::vector<int> allowed_cpus() {
  cpu_set_t set;
  std::vector<int> cpus;
  if (sched_getaffinity(0, sizeof set, &set) != 0) return cpus;
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu)
    if (CPU_ISSET(cpu, &set)) cpus.push_back(cpu);
  return cpus;
}

int64_t WakeupProbe::now_ns() { return monotonic_ns(); }

WakeupSpan WakeupProbe::between(int64_t from_ns, int64_t to_ns) const {
  WakeupSpan span;
  auto period_of = [this](int64_t t_ns) {
    return (t_ns - first_ns_ + kPeriodNs - 1) / kPeriodNs;
  };  // first due at or after
  const int64_t first = std::max<int64_t>(0, period_of(from_ns)), last = std::max<int64_t>(0, period_of(to_ns));
  span.periods = last - first;
  std::set<int64_t> late_periods;
  for (const auto& t : threads_) {
    if (t->thread.joinable()) continue;
    WakeupSpan::Cpu cpu;
    cpu.cpu = t->cpu;
    for (const LateWakeup& w : t->late) {
      const int64_t period = (w.scheduled_ns - first_ns_) / kPeriodNs;
      if (period < first || period >= last) continue;
      ++cpu.late;
      cpu.max_late_ns = std::max(cpu.max_late_ns, w.late_ns);
      late_periods.insert(period);
      span.late.push_back(w);
    }
    span.per_cpu.push_back(cpu);
  }
  span.periods_with_a_late_wakeup = static_cast<int64_t>(late_periods.size());
  return span;
}

void write_late_wakeups(const std::string& path, const std::vector<LateWakeup>& late) {
  std::ostringstream out;
  out << "cpu,scheduled_ns,late_us\n";
  for (const LateWakeup& w : late)
    out << fmt::format("{},{},{:.1f}\n", w.cpu, w.scheduled_ns, 1e-3 * static_cast<double>(w.late_ns));
  write_file_atomically(path, out.str());
}

WakeupCounts WakeupProbe::total() const {
  return {wakeups_.load(std::memory_order_relaxed), late_.load(std::memory_order_relaxed),
          max_late_ns_.load(std::memory_order_relaxed)};
}

WakeupCounts WakeupProbe::take() {
  const WakeupCounts now = total();
  WakeupCounts since{now.wakeups - taken_.wakeups, now.late - taken_.late,
                     max_since_take_ns_.exchange(0, std::memory_order_relaxed)};
  taken_ = now;
  return since;
}

}  // namespace sbw
