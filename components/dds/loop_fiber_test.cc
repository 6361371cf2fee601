// LoopFiber (dds/loop_fiber.h): who resumes the loop, and that no arrival is lost.
#include "dds/loop_fiber.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace sbw {
namespace {

using namespace std::chrono_literals;

// Asked afresh each time (an inlined pthread_self() may be reused across a wait).
__attribute__((noinline)) std::thread::id current_thread() { return std::this_thread::get_id(); }

// Returns once the loop is suspended waiting for samples (however long the
// host takes to get it there), and a moment more for its thread to let go.
void suspended(const LoopFiber& fiber) {
  while (!fiber.suspended_for_samples()) std::this_thread::sleep_for(100us);
  std::this_thread::sleep_for(2ms);
}

TEST(LoopFiber, ASampleArrivingWhileTheLoopWaitsRunsTheLoopOnTheArrivingThread) {
  LoopFiber fiber;
  std::thread::id after_wait;
  std::atomic<bool> waiting{false};
  std::thread arriving;
  bool on_middleware_before = true, on_middleware_after = false;
  const RunOutcome outcome = fiber.run([&] {
    EXPECT_TRUE(fiber.in_loop());
    on_middleware_before = fiber.on_middleware_thread();
    arriving = std::thread([&] {
      while (!waiting.load()) std::this_thread::sleep_for(1ms);
      suspended(fiber);
      fiber.samples_arrived();
    });
    waiting.store(true);
    fiber.wait_for_samples(SteadyClock::now() + 10s);
    after_wait = current_thread();
    on_middleware_after = fiber.on_middleware_thread();
    return RunOutcome{};
  });
  EXPECT_FALSE(on_middleware_before) << "started on the driver";
  EXPECT_TRUE(on_middleware_after) << "the arriving thread runs it, and takes in nothing meanwhile";
  EXPECT_FALSE(fiber.on_middleware_thread()) << "outside the loop";
  const std::thread::id arriving_id = arriving.get_id();
  arriving.join();
  EXPECT_TRUE(outcome.completed());
  EXPECT_EQ(after_wait, arriving_id) << "the loop went on on the thread that delivered the sample";
  EXPECT_EQ(fiber.resumes().by_middleware, 1);
  EXPECT_EQ(fiber.resumes().by_driver, 1);  // the start
  EXPECT_FALSE(fiber.in_loop());
}

TEST(LoopFiber, AWaitWithoutSamplesEndsAtItsTimeoutOnTheDriver) {
  LoopFiber fiber;
  const std::thread::id driver = std::this_thread::get_id();
  const auto start = SteadyClock::now();
  SteadyClock::time_point woke;
  fiber.run([&] {
    fiber.wait_for_samples(start + 30ms);
    woke = SteadyClock::now();
    EXPECT_EQ(current_thread(), driver);
    return RunOutcome{};
  });
  EXPECT_GE(woke - start, 30ms);
}

TEST(LoopFiber, SleepUntilIgnoresSamplesAndReturnsOnTheDriverAtItsTime) {
  LoopFiber fiber;
  const std::thread::id driver = std::this_thread::get_id();
  std::atomic<bool> stop{false};
  std::thread noisy([&] {
    while (!stop.load()) {
      fiber.samples_arrived();
      std::this_thread::sleep_for(1ms);
    }
  });
  const auto until = SteadyClock::now() + 40ms;
  SteadyClock::time_point woke;
  fiber.run([&] {
    fiber.sleep_until(until);
    woke = SteadyClock::now();
    EXPECT_EQ(current_thread(), driver);
    return RunOutcome{};
  });
  stop.store(true);
  noisy.join();
  EXPECT_GE(woke, until);
}

// A lost arrival would leave the wait to its 10 s timeout, after which the
// driver resumes the loop: the driver resumes it only for the start.
TEST(LoopFiber, AnArrivalBeforeTheWaitIsNotLost) {
  LoopFiber fiber;
  fiber.run([&] {
    fiber.samples_arrived();                           // delivered in place, while the loop runs
    fiber.wait_for_samples(SteadyClock::now() + 10s);  // returns at once: there is something to look at
    return RunOutcome{};
  });
  EXPECT_EQ(fiber.resumes().by_driver, 1) << "the start only: the wait did not time out";
}

// Two threads deliver 4,000 samples, each one once the loop has seen every
// earlier one and waits for more (the moment a wake-up can be lost, and no
// later arrival to make up for it); the loop consumes what it sees and waits
// with a 10 s timeout. One lost wake-up would end a wait at its timeout.
// (The driver may resume the loop more than once: an arrival while it still
// holds the loop after a wait is looked at by the driver itself.)
TEST(LoopFiber, NoArrivalIsLostUnderConcurrentDelivery) {
  LoopFiber fiber;
  constexpr int kPerThread = 2000;
  std::atomic<int> produced{0}, consumed{0};
  int waits = 0, timed_out = 0;
  std::atomic<bool> go{false};
  std::vector<std::thread> producers;
  for (int t = 0; t < 2; ++t)
    producers.emplace_back([&] {
      while (!go.load()) std::this_thread::yield();
      for (int i = 0; i < kPerThread; ++i) {
        while (!fiber.suspended_for_samples() || consumed.load() != produced.load()) std::this_thread::yield();
        produced.fetch_add(1);
        fiber.samples_arrived();
      }
    });
  fiber.run([&] {
    go.store(true);
    while (consumed.load() < 2 * kPerThread) {
      const int now = produced.load();
      if (now > consumed.load()) {
        consumed.store(now);
        continue;
      }
      ++waits;
      const auto until = SteadyClock::now() + 10s;
      fiber.wait_for_samples(until);
      timed_out += SteadyClock::now() >= until;
    }
    return RunOutcome{};
  });
  for (std::thread& p : producers) p.join();
  EXPECT_EQ(consumed.load(), 2 * kPerThread);
  EXPECT_EQ(timed_out, 0) << "a wake-up was lost: " << timed_out << " of " << waits << " waits ended at their timeout";
}

// A real-time step: the loop waits for its input until the next release,
// the receive thread runs the step, and the loop sleeps until that release.
// The driver already sleeps until then: it is not woken to re-arm. A sooner
// wake-up time does wake it (once), and the loop returns on it at that time.
void a_step_on_the_receive_thread_then_sleep(LoopFiber& fiber, std::chrono::milliseconds sleep_before_release) {
  const std::thread::id driver = std::this_thread::get_id();
  const auto release = SteadyClock::now() + 300ms;
  std::atomic<bool> waiting{false};
  std::thread arriving;
  SteadyClock::time_point woke;
  fiber.run([&] {
    arriving = std::thread([&] {
      while (!waiting.load()) std::this_thread::sleep_for(1ms);
      suspended(fiber);
      fiber.samples_arrived();
    });
    waiting.store(true);
    fiber.wait_for_samples(release);
    EXPECT_NE(current_thread(), driver) << "the step ran on the receive thread";
    fiber.sleep_until(release - sleep_before_release);
    woke = SteadyClock::now();
    EXPECT_EQ(current_thread(), driver);
    return RunOutcome{};
  });
  arriving.join();
  EXPECT_GE(woke, release - sleep_before_release);
}

TEST(LoopFiber, TheDriversTimerIsMovedSoonerInPlaceWithoutWakingIt) {
  LoopFiber same;
  a_step_on_the_receive_thread_then_sleep(same, 0ms);
  EXPECT_EQ(same.resumes().by_middleware, 1);
  EXPECT_EQ(same.resumes().driver_rearmed, 0) << "the loop sleeps until the time the driver sleeps until";
  EXPECT_EQ(same.resumes().driver_idle_wakeups, 0);
  LoopFiber sooner;
  a_step_on_the_receive_thread_then_sleep(sooner, 150ms);
  EXPECT_EQ(sooner.resumes().driver_rearmed, 1);
  EXPECT_EQ(sooner.resumes().driver_idle_wakeups, 0) << "the driver woke once, at the sooner time, and ran the loop";
}

// realtime.wake: input - the receive thread runs step k mid-period and the
// loop waits for the input of k+1 until the next deadline, 2 ms on, never
// sleeping until a release. The driver's timer, armed at step k's deadline,
// is moved to the next one in place: the driver is not woken every period
// only to sleep again (with a condition variable it was: once a step).
TEST(LoopFiber, ALoopThatMovesItsDeadlineOnWhileTheReceiveThreadRunsItDoesNotWakeTheDriver) {
  constexpr int kSteps = 25;
  constexpr auto kPeriod = 2ms;
  LoopFiber fiber;
  const auto start = SteadyClock::now() + 5ms;
  std::atomic<int> waiting_for{-1};
  std::thread arriving;
  int on_receive_thread = 0;
  const std::thread::id driver = std::this_thread::get_id();
  fiber.run([&] {
    arriving = std::thread([&] {
      for (int k = 0; k < kSteps; ++k) {
        while (waiting_for.load() < k) std::this_thread::sleep_for(50us);
        std::this_thread::sleep_until(start + k * kPeriod + kPeriod / 2);  // mid-period
        fiber.samples_arrived();
      }
    });
    for (int k = 0; k < kSteps; ++k) {
      waiting_for.store(k);
      fiber.wait_for_samples(start + (k + 1) * kPeriod);  // the step's deadline
      on_receive_thread += current_thread() != driver ? 1 : 0;
    }
    return RunOutcome{};
  });
  arriving.join();
  const LoopFiber::Resumes r = fiber.resumes();
  // A sample delayed past its deadline (a loaded machine) is taken by the
  // driver at the deadline instead: that is a resume, not an idle wake-up.
  // Where the host delayed most of them, this test shows nothing.
  if (on_receive_thread < kSteps / 2)
    GTEST_SKIP() << "the host delayed the samples past their 1 ms margins: " << on_receive_thread << " of " << kSteps
                 << " steps ran on the arriving thread";
  EXPECT_LE(r.driver_idle_wakeups, 2) << "the driver was woken at deadlines the loop had moved on from";
}

// The setup (the process's real-time scheduling) runs once on each thread
// that resumes the loop from the middleware, before its first step there,
// and never on the driver, which has it already.
TEST(LoopFiber, EachMiddlewareThreadRunsTheThreadSetupOnceBeforeItFirstRunsTheLoop) {
  LoopFiber fiber;
  std::mutex m;
  std::vector<std::thread::id> set_up;
  fiber.set_thread_setup([&] {
    std::lock_guard<std::mutex> lock(m);
    set_up.push_back(current_thread());
  });
  constexpr int kWaits = 6;
  std::atomic<int> waits{0};
  std::vector<std::thread::id> ran_on;
  std::vector<std::thread> arriving;
  std::vector<std::thread::id> arriving_ids;
  fiber.run([&] {
    // Two threads deliver in turn; each resumes the loop three times.
    for (int t = 0; t < 2; ++t) {
      arriving.emplace_back([&, t] {
        for (int i = t; i < kWaits; i += 2) {
          while (waits.load() != i + 1) std::this_thread::sleep_for(1ms);
          suspended(fiber);
          fiber.samples_arrived();
        }
      });
      arriving_ids.push_back(arriving.back().get_id());
    }
    for (int i = 0; i < kWaits; ++i) {
      waits.store(i + 1);
      fiber.wait_for_samples(SteadyClock::now() + 10s);
      ran_on.push_back(current_thread());
    }
    return RunOutcome{};
  });
  for (std::thread& t : arriving) t.join();
  ASSERT_EQ(ran_on.size(), static_cast<std::size_t>(kWaits));
  // Normally both threads ran it (an arrival before the loop suspended lets
  // it go on on the driver instead: then fewer, which the rule still covers).
  std::set<std::thread::id> ran_elsewhere;
  for (const std::thread::id& id : ran_on)
    if (id != std::this_thread::get_id()) ran_elsewhere.insert(id);
  EXPECT_GE(ran_elsewhere.size(), 1u);
  EXPECT_EQ(fiber.resumes().middleware_threads, static_cast<int64_t>(ran_elsewhere.size()));
  EXPECT_EQ(set_up.size(), ran_elsewhere.size()) << "once per thread, never on the driver";
  EXPECT_EQ(std::set<std::thread::id>(set_up.begin(), set_up.end()), ran_elsewhere);
  for (const std::thread::id& id : ran_elsewhere) EXPECT_TRUE(id == arriving_ids[0] || id == arriving_ids[1]);
}

TEST(LoopFiber, WhatTheLoopThrowsIsRethrownByRun) {
  LoopFiber fiber;
  EXPECT_THROW(fiber.run([]() -> RunOutcome { throw std::runtime_error("step failed"); }), std::runtime_error);
  // And the fiber runs the next loop as if new.
  EXPECT_TRUE(fiber.run([] { return RunOutcome{}; }).completed());
}

}  // namespace
}  // namespace sbw
