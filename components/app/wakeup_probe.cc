#include "app/wakeup_probe.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>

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

WakeupProbe::WakeupProbe(bool fifo) : want_fifo_(fifo), thread_([this] { loop(); }) {}

bool WakeupProbe::fifo() const {
  while (fifo_.load() < 0) std::this_thread::yield();
  return fifo_.load() == 1;
}

WakeupProbe::~WakeupProbe() {
  stop_ = true;
  thread_.join();
}

void WakeupProbe::loop() {
  sched_param top{};
  top.sched_priority = sched_get_priority_max(SCHED_FIFO);
  fifo_ = want_fifo_ && pthread_setschedparam(pthread_self(), SCHED_FIFO, &top) == 0 ? 1 : 0;
  int64_t next = monotonic_ns() + kPeriodNs;
  while (!stop_.load(std::memory_order_relaxed)) {
    const timespec at{static_cast<time_t>(next / 1000000000), static_cast<long>(next % 1000000000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) != 0) {
    }  // EINTR: sleep on to the same time
    const int64_t late_ns = std::max<int64_t>(0, monotonic_ns() - next);
    wakeups_.fetch_add(1, std::memory_order_relaxed);
    if (late_ns > kLateNs) late_.fetch_add(1, std::memory_order_relaxed);
    raise_to(max_late_ns_, late_ns);
    raise_to(max_since_take_ns_, late_ns);
    next += kPeriodNs;  // not from now: the periods slept through are wake-ups too, each late
  }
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
