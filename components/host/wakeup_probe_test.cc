#include "host/wakeup_probe.h"

#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <utility>
#include <vector>
#include <thread>

namespace sbw {
namespace {

using Clock = std::chrono::steady_clock;

// One wake-up for every period due while it ran, counted whether or not the
// machine woke it on time (a thread held up counts the periods it slept
// through as late ones): after stop(), exactly the periods due from its
// first to the stop, never one not yet due.
TEST(WakeupProbe, CountsAWakeUpForEveryPeriodDueUntilItStops) {
  WakeupProbe probe(false);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  probe.stop();
  const int64_t due = (probe.stopped_at_ns() - probe.first_due_ns() + WakeupProbe::kPeriodNs - 1) /
                      WakeupProbe::kPeriodNs;  // the periods due before the stop
  EXPECT_GE(due, 298) << "it ran 300 ms at least, its first period due 2 ms after the start";
  const WakeupCounts counts = probe.total();
  EXPECT_EQ(counts.wakeups, due * static_cast<int64_t>(probe.threads()));
  EXPECT_LE(counts.late, counts.wakeups);
  EXPECT_EQ(probe.between(probe.first_due_ns(), probe.stopped_at_ns()).periods, due);
}

// What a probe on CPU 0 counts while a SCHED_FIFO 10 thread holds that CPU
// for 30 ms.
WakeupCounts counts_while_cpu0_is_held(WakeupProbe& probe, double& span_ms) {
  const auto start = Clock::now();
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
  const WakeupCounts counts = probe.take();
  span_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  return counts;
}

// The policy and priority of every thread of this process but the calling one.
std::vector<std::pair<int, int>> policies_of_other_threads() {
  std::vector<std::pair<int, int>> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc/self/task")) {
    const pid_t tid = static_cast<pid_t>(std::stol(e.path().filename().string()));
    if (tid == static_cast<pid_t>(syscall(SYS_gettid))) continue;
    sched_param p{};
    sched_getparam(tid, &p);
    out.emplace_back(sched_getscheduler(tid), p.sched_priority);
  }
  return out;
}

// A stall of the probe's thread is a late wake-up for every period it held
// the thread, as in cyclictest (the periods slept through are not skipped),
// the latest about 30 ms late - at SCHED_OTHER. At SCHED_FIFO 99 its threads
// are at that priority, above the loop's threads (which the kernel then
// preempts for it: what it counts is the kernel's and the hypervisor's).
// Needs root.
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
    double span_ms = 0;
    const WakeupCounts stalled = counts_while_cpu0_is_held(probe, span_ms);
    EXPECT_GE(stalled.late, 25) << stalled.wakeups << " wake-ups";
    EXPECT_GE(stalled.max_late_ns, 25'000'000) << stalled.max_late_ns;
    EXPECT_LE(stalled.max_late_ns, span_ms * 1e6) << "no later than the time it was watched";
    EXPECT_GE(probe.total().late, stalled.late);
  }
  {
    WakeupProbe probe(true);
    EXPECT_TRUE(probe.fifo());
    for (const auto& [policy, priority] : policies_of_other_threads()) {
      EXPECT_EQ(policy, SCHED_FIFO);
      EXPECT_EQ(priority, sched_get_priority_max(SCHED_FIFO));
    }
  }
  ASSERT_EQ(sched_setaffinity(0, sizeof before, &before), 0);
}

}  // namespace
}  // namespace sbw
