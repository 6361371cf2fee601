#include "host/kernel_threads.h"

#include <gtest/gtest.h>
#include <unistd.h>

namespace sbw {
namespace {

// proc(5): pid (comm) state ppid pgrp session tty_nr tpgid flags minflt cminflt majflt cmajflt
// utime stime cutime cstime priority nice num_threads itrealvalue starttime ...
std::string stat_line(int pid, const std::string& comm, int ppid, int64_t starttime) {
  return std::to_string(pid) + " (" + comm + ") I " + std::to_string(ppid) +
         " 0 0 0 -1 2129984 0 0 0 0 0 2 0 0 20 0 1 0 " + std::to_string(starttime) + " 0 0 18446744073709551615\n";
}

TEST(KernelThreads, ParsesAKernelThreadAndIgnoresEveryOtherProcess) {
  const auto k = parse_kernel_thread(stat_line(350, "kdamond.0", 2, 282472), "28402955 1925310 146\n");
  ASSERT_TRUE(k.has_value());
  EXPECT_EQ(k->name, "kdamond.0");
  EXPECT_EQ(k->start_ticks, 282472);
  EXPECT_EQ(k->run_ns, 28402955);
  EXPECT_TRUE(parse_kernel_thread(stat_line(2, "kthreadd", 0, 1), "5 0 1").has_value()) << "kthreadd itself";
  EXPECT_FALSE(parse_kernel_thread(stat_line(900, "sbw", 1, 5), "5 0 1").has_value()) << "a user process";
  // A comm may hold spaces and parentheses: it ends at the last ')'.
  const auto odd = parse_kernel_thread(stat_line(12, "kworker/0:1 (x)", 2, 7), "9 0 1");
  ASSERT_TRUE(odd.has_value());
  EXPECT_EQ(odd->name, "kworker/0:1 (x)");
}

TEST(KernelThreads, RejectsMalformedText) {
  EXPECT_FALSE(parse_kernel_thread("", "1 2 3").has_value());
  EXPECT_FALSE(parse_kernel_thread("12 (kworker) I 2 0 0", "1 2 3").has_value()) << "cut before starttime";
  EXPECT_FALSE(parse_kernel_thread(stat_line(12, "kworker", 2, 7), "").has_value()) << "no schedstat";
  EXPECT_FALSE(parse_kernel_thread(stat_line(12, "kworker", 2, 7), "-5 0 0").has_value());
}

TEST(KernelThreadsBetween, SumsByNameMostFirstAndCountsAReusedPidFromItsStart) {
  const std::map<int, KernelThreadTime> before = {
      {10, {"kdamond.0", 100, 1'000'000}}, {11, {"kworker/0:1-events", 50, 5'000'000}}, {12, {"old", 60, 9'000'000}}};
  const std::map<int, KernelThreadTime> after = {
      {10, {"kdamond.0", 100, 4'000'000}},                // 3 ms
      {11, {"kworker/0:1-mm_percpu_wq", 50, 5'500'000}},  // renamed, same thread: 0.5 ms
      {12, {"new", 900, 2'000'000}},                      // pid reused: all 2 ms
      {13, {"ksoftirqd/0", 70, 0}}};                      // started, never ran
  const KernelThreadsCpu cpu = kernel_threads_between(before, after);
  EXPECT_NEAR(cpu.seconds, 5.5e-3, 1e-12);
  ASSERT_EQ(cpu.by_name.size(), 3u);
  EXPECT_EQ(cpu.by_name[0].first, "kdamond.0");
  EXPECT_NEAR(cpu.by_name[0].second, 3e-3, 1e-12);
  EXPECT_EQ(cpu.by_name[1].first, "new");
  EXPECT_EQ(cpu.by_name[2].first, "kworker/0:1-mm_percpu_wq");
  EXPECT_EQ(
      kernel_threads_line(cpu, 10.0),
      "kernel threads ran 5.5 ms of CPU in 10.0 s (kdamond.0 3.0 ms, new 2.0 ms, kworker/0:1-mm_percpu_wq 0.5 ms)");
}

TEST(KernelThreads, ReadsThisMachinesKernelThreads) {
#ifndef __linux__
  GTEST_SKIP() << "Linux only";
#endif
  const std::map<int, KernelThreadTime> threads = read_kernel_threads();
  ASSERT_TRUE(threads.count(2)) << "kthreadd";
  EXPECT_EQ(threads.at(2).name, "kthreadd");
  EXPECT_FALSE(threads.count(static_cast<int>(getpid()))) << "this test is no kernel thread";
  EXPECT_GT(threads.size(), 1u);
  EXPECT_TRUE(read_kernel_threads("/nonexistent").empty());
}

}  // namespace
}  // namespace sbw
