#include "host/host_cpu.h"

#include <gtest/gtest.h>
#include <unistd.h>

namespace sbw {
namespace {

// The kernel's format (proc(5)): the sum line, then one per CPU, then others.
constexpr const char* kTwoCpus =
    "cpu  5345027 2671 718480 2731831 17489 0 80720 180095 0 0\n"
    "cpu0 2611928 1313 346563 1443539 3179 0 39786 91437 0 0\n"
    "cpu1 2733099 1357 371916 1288292 14310 0 40934 88658 0 0\n"
    "intr 123 0 1\n"
    "ctxt 987654\n";

TEST(HostCpu, ParsesTheSumLineAndCountsTheCpus) {
  const auto t = parse_proc_stat(kTwoCpus);
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->busy, 5345027 + 2671 + 718480 + 0 + 80720);
  EXPECT_EQ(t->idle, 2731831 + 17489);
  EXPECT_EQ(t->steal, 180095);
  EXPECT_EQ(t->cpus, 2);
}

TEST(HostCpu, RejectsTextWithoutAWholeSumLine) {
  EXPECT_FALSE(parse_proc_stat("").has_value());
  EXPECT_FALSE(parse_proc_stat("intr 1 2 3\n").has_value());
  EXPECT_FALSE(parse_proc_stat("cpu  1 2 3 4\n").has_value()) << "no steal field";
  EXPECT_FALSE(parse_proc_stat("cpu  1 2 x 4 5 6 7 8\n").has_value());
}

TEST(HostCpu, SharesBetweenTwoReadingsSumToOneHundred) {
  const HostCpuTicks a{1000, 5000, 100, 2};
  const HostCpuTicks b{1600, 5300, 200, 2};  // 600 busy, 300 idle, 100 stolen
  const auto s = host_cpu_between(a, b);
  ASSERT_TRUE(s.has_value());
  EXPECT_DOUBLE_EQ(s->busy_percent, 60.0);
  EXPECT_DOUBLE_EQ(s->idle_percent, 30.0);
  EXPECT_DOUBLE_EQ(s->steal_percent, 10.0);
  EXPECT_EQ(s->cpus, 2);
  EXPECT_FALSE(host_cpu_between(a, a).has_value()) << "no tick passed";
  EXPECT_FALSE(host_cpu_between(b, a).has_value()) << "counters went back";
  EXPECT_FALSE(host_cpu_between(std::nullopt, b).has_value());
}

// The tick samples user and system time and misses a loop that wakes in step
// with it; idle and steal are exact. With the readings' times, busy is what
// the wall clock leaves: 1 s of 2 CPUs is 2 x USER_HZ ticks.
TEST(HostCpu, BusyIsTheElapsedTimeLessIdleAndStealWhenTheReadingsHaveTheirTimes) {
  const int64_t hz = sysconf(_SC_CLK_TCK);
  const HostCpuTicks a{1000, 5000, 100, 2, 10.0};
  const HostCpuTicks b{1001, 5000 + hz * 3 / 2, 100 + hz / 10, 2, 11.0};  // the tick saw 1 busy tick
  const auto s = host_cpu_between(a, b);
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->idle_percent, 75.0, 1e-9);
  EXPECT_NEAR(s->steal_percent, 5.0, 1e-9);
  EXPECT_NEAR(s->busy_percent, 20.0, 1e-9) << "not the 1 sampled tick's 0.6 %";
  // Idle and steal beyond the elapsed time (rounding of the tick counters): busy 0, never negative.
  const HostCpuTicks c{1001, 5000 + 3 * hz, 100, 2, 11.0};
  const auto t = host_cpu_between(a, c);
  ASSERT_TRUE(t.has_value());
  EXPECT_DOUBLE_EQ(t->busy_percent, 0.0);
  EXPECT_NEAR(t->idle_percent + t->steal_percent, 100.0, 1e-9);
}

TEST(HostCpu, ReadsThisMachine) {
  const auto t = read_host_cpu();
  ASSERT_TRUE(t.has_value()) << "/proc/stat";
  EXPECT_EQ(t->cpus, sysconf(_SC_NPROCESSORS_ONLN));
  EXPECT_GT(t->busy + t->idle, 0);
  EXPECT_FALSE(read_host_cpu("/nonexistent/stat").has_value());
}

TEST(HostCpu, ProcessCpuCountsWorkDone) {
  const ProcessCpu before = process_cpu_now();
  volatile double x = 0;
  for (int i = 0; i < 20000000; ++i) x = x + 1e-9 * i;
  const ProcessCpu used = process_cpu_now() - before;
  EXPECT_GT(used.user_seconds + used.system_seconds, 0.001) << "20 million additions";
  EXPECT_GE(used.system_seconds, 0.0);
}

}  // namespace
}  // namespace sbw
