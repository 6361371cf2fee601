#include "host/wakeup_probe.h"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <chrono>
#include <thread>

namespace sbw {
namespace {

using Clock = std::chrono::steady_clock;

// One wake-up a millisecond, counted whether or not the machine was late:
// the count follows the time the probe ran.
TEST(WakeupProbe, WakesOnceAMillisecond) {
  const auto start = Clock::now();
  WakeupCounts counts;
  {
    WakeupProbe probe(false);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    counts = probe.take();
  }
  const double ran_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  EXPECT_LE(counts.wakeups, ran_ms + 1) << counts.wakeups << " wake-ups in " << ran_ms << " ms";
  EXPECT_GE(counts.wakeups, 0.5 * 300) << counts.wakeups << " wake-ups in " << ran_ms << " ms";
  EXPECT_LE(counts.late, counts.wakeups);
}

// What a probe on CPU 0 counts while a SCHED_FIFO 10 thread holds that CPU
// for 30 ms.
WakeupCounts counts_while_cpu0_is_held(WakeupProbe& probe) {
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  probe.take();
  sched_param fifo{};
  fifo.sched_priority = 10;
  EXPECT_EQ(pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo), 0);
  const auto until = Clock::now() + std::chrono::milliseconds(30);
  while (Clock::now() < until) {
  }  // CPU 0 is this thread's for 30 ms, against any thread of a lower priority
  sched_param other{};
  EXPECT_EQ(pthread_setschedparam(pthread_self(), SCHED_OTHER, &other), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return probe.take();
}

// A stall of the probe's thread is a late wake-up for every period it held
// the thread, as in cyclictest (the periods slept through are not skipped),
// the latest about 30 ms late - at SCHED_OTHER; at SCHED_FIFO 99 the probe
// preempts the thread that holds its CPU, as it would a loop's thread, so
// what it counts is the kernel's and the hypervisor's. Needs root.
TEST(WakeupProbe, AStallOfItsCpuIsALateWakeUpForEveryPeriodItHeldUnlessItsPriorityIsHigher) {
  if (geteuid() != 0) GTEST_SKIP() << "needs SCHED_FIFO (root)";
  cpu_set_t one, before;
  ASSERT_EQ(sched_getaffinity(0, sizeof before, &before), 0);
  CPU_ZERO(&one);
  CPU_SET(0, &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof one, &one), 0);  // the probes' threads inherit CPU 0
  {
    WakeupProbe probe(false);
    EXPECT_FALSE(probe.fifo());
    const WakeupCounts stalled = counts_while_cpu0_is_held(probe);
    EXPECT_GE(stalled.late, 25) << stalled.wakeups << " wake-ups";
    EXPECT_GE(stalled.max_late_ns, 25'000'000) << stalled.max_late_ns;
    EXPECT_LT(stalled.max_late_ns, 1'000'000'000) << stalled.max_late_ns;
    EXPECT_GE(probe.total().late, stalled.late);
  }
  {
    WakeupProbe probe(true);
    EXPECT_TRUE(probe.fifo());
    const WakeupCounts held = counts_while_cpu0_is_held(probe);
    EXPECT_LT(held.late, 10) << held.wakeups << " wake-ups, the latest " << held.max_late_ns << " ns late";
    EXPECT_LT(held.max_late_ns, 20'000'000) << "never held for the 30 ms";
  }
  ASSERT_EQ(sched_setaffinity(0, sizeof before, &before), 0);
}

}  // namespace
}  // namespace sbw
