#include "app/wakeup_probe.h"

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
    WakeupProbe probe;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    counts = probe.take();
  }
  const double ran_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  EXPECT_LE(counts.wakeups, ran_ms + 1) << counts.wakeups << " wake-ups in " << ran_ms << " ms";
  EXPECT_GE(counts.wakeups, 0.5 * 300) << counts.wakeups << " wake-ups in " << ran_ms << " ms";
  EXPECT_LE(counts.late, counts.wakeups);
}

// A stall of the probe's thread - a SCHED_FIFO thread holding its CPU for
// 30 ms - is 30 late wake-ups, as in cyclictest (the periods slept through
// are not skipped), the latest about 30 ms late. Needs root (SCHED_FIFO).
TEST(WakeupProbe, AStallOfItsCpuIsALateWakeUpForEveryPeriodItHeld) {
  if (geteuid() != 0) GTEST_SKIP() << "needs SCHED_FIFO (root)";
  cpu_set_t one, before;
  ASSERT_EQ(sched_getaffinity(0, sizeof before, &before), 0);
  CPU_ZERO(&one);
  CPU_SET(0, &one);
  ASSERT_EQ(sched_setaffinity(0, sizeof one, &one), 0);  // the probe's thread inherits CPU 0
  WakeupProbe probe;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  probe.take();
  sched_param fifo{};
  fifo.sched_priority = 10;
  ASSERT_EQ(pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo), 0);
  const auto until = Clock::now() + std::chrono::milliseconds(30);
  while (Clock::now() < until) {
  }  // CPU 0 is this thread's alone for 30 ms
  sched_param other{};
  ASSERT_EQ(pthread_setschedparam(pthread_self(), SCHED_OTHER, &other), 0);
  ASSERT_EQ(sched_setaffinity(0, sizeof before, &before), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const WakeupCounts stalled = probe.take();
  EXPECT_GE(stalled.late, 25) << stalled.wakeups << " wake-ups";
  EXPECT_GE(stalled.max_late_ns, 25'000'000) << stalled.max_late_ns;
  EXPECT_LT(stalled.max_late_ns, 1'000'000'000) << stalled.max_late_ns;
  EXPECT_GE(probe.total().late, stalled.late);
}

}  // namespace
}  // namespace sbw
