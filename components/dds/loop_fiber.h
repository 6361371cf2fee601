#pragma once
// The step loop of a DDS process as a fiber that the thread which received
// its input resumes (dds.step_on_receive, on by default).
//
// Why: with the loop in a thread of its own, every sample costs two
// wake-ups - the middleware's receive thread, then the loop thread it
// signals - where a DDS tool answering from its receive thread needs one
// (docs/benchmarks/distributed-experiments.md, "Steps on the receive thread"). Here the receive
// thread runs the step itself when a sample arrives while the loop waits
// for one: one wake-up per hop.
//
// Who runs the loop: one thread at a time (whoever holds run_mutex_), until
// the loop waits again (wait_for_samples, sleep_until); then it returns to
// that thread. The driver - the thread that called run() - resumes it for
// timeouts and release times, so timer wake-ups stay on the loop thread
// (its real-time priority and CPUs). A middleware callback never blocks:
// if another thread holds run_mutex_ (running the loop, or only looking
// whether it is due), it only counts the arrival, and every holder looks
// again after it lets go.
//
// The driver sleeps on a timerfd, which whoever ran the loop last sets to
// the loop's next time (a deadline, a release). A condition variable
// cannot be moved later without waking its sleeper: a receive thread that
// ran step k and left the loop waiting for the inputs of k+1 would have
// the driver wake at step k's deadline only to sleep again - a wake-up per
// step for nothing, in every process whose steps the inputs start
// (realtime.wake: input). The timerfd is set later or sooner in place.
//
// The loop's code does not know which thread it is on; nothing in it may
// keep a thread's identity across a wait. The compiler may: glibc declares
// pthread_self() and errno's address const, so a function that asks before
// and after a wait can be given the old thread's answer (an inlined
// in_loop() was). in_loop() is therefore out of line.

#include <atomic>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

#include "runtime/run_outcome.h"
#include "runtime/transport.h"

namespace sbw {

class LoopFiber {
 public:
  LoopFiber();
  ~LoopFiber();
  LoopFiber(const LoopFiber&) = delete;
  LoopFiber& operator=(const LoopFiber&) = delete;

  // Runs `loop` to its end in the fiber and returns its result; rethrows
  // what it threw. The calling thread is the driver.
  RunOutcome run(const std::function<RunOutcome()>& loop);

  // Run once by each middleware thread when it first delivers a sample (the
  // loop thread's scheduling for the threads on the loop's path), so before
  // it can run the loop. Set it before run(); a thread that delivered
  // samples before it was set is set up at its next one.
  void set_thread_setup(std::function<void()> setup) {
    thread_setup_ = std::move(setup);
    has_thread_setup_.store(true, std::memory_order_release);
  }

  // From a middleware thread: samples arrived (they can be taken now).
  void samples_arrived();

  // True if the calling code runs inside the loop (on whatever thread).
  bool in_loop() const;
  // Inside the loop, on a middleware thread: while it runs the loop that
  // thread takes in nothing more, so what the host received since waits
  // until the loop does.
  bool on_middleware_thread() const;
  // Inside the loop: returns when samples may have arrived since the loop
  // last looked, or at `until` - possibly on another thread.
  void wait_for_samples(SteadyClock::time_point until);
  // Inside the loop: returns at `t`, on the driver thread.
  void sleep_until(SteadyClock::time_point t);
  // From outside the loop: it is suspended in wait_for_samples() (no thread runs it).
  bool suspended_for_samples() const { return wait_.load() == Wait::kSamples && runner_.load() == std::thread::id{}; }

  // How often the loop was resumed by the driver and by middleware threads;
  // how often a middleware thread that ran it moved the driver's timer
  // sooner (a system call, no wake-up); and how often the driver woke and
  // found nothing to do (the loop still waiting, or run by another thread):
  // the wake-ups of the loop thread that are spent for nothing.
  struct Resumes {
    int64_t by_driver = 0;
    int64_t by_middleware = 0;
    int64_t driver_rearmed = 0;
    int64_t driver_idle_wakeups = 0;
    int64_t middleware_threads = 0;  // distinct middleware threads that ran the loop
    int64_t setup_threads = 0;       // distinct middleware threads set up (delivered a sample or ran the loop)
  };
  Resumes resumes() const {
    return {by_driver_.load(),           by_middleware_.load(),      driver_rearmed_.load(),
            driver_idle_wakeups_.load(), middleware_threads_.load(), setup_threads_.load()};
  }

 private:
  enum class Wait : int { kIdle, kStart, kRunning, kSamples, kTime, kDone };
  bool due(Wait w, bool driver) const;
  void try_resume(bool driver);
  // With run_mutex_ held: the loop until it waits or ends; then the driver's
  // timer to the loop's next time. Returns how the loop waits.
  Wait resume_locked(bool driver);
  void arm_driver(int64_t ns);
  void first_run_on_this_thread();
  void set_up_this_thread();  // thread_setup_, once per thread
  void suspend(Wait w, SteadyClock::time_point until);

  struct Context;  // the fiber and the context that resumed it (Boost.Context)
  std::unique_ptr<Context> context_;
  const uint64_t id_;     // unique per fiber of the process (first_run_on_this_thread)
  std::mutex run_mutex_;  // held by the thread running the loop
  std::atomic<std::thread::id> runner_{};
  std::thread::id driver_{};  // the thread in run()
  std::atomic<Wait> wait_{Wait::kIdle};
  std::atomic<int64_t> until_ns_{0};        // when the loop wants to run again at the latest
  std::atomic<uint64_t> arrivals_{0};       // samples_arrived() calls
  std::atomic<uint64_t> seen_arrivals_{0};  // arrivals_ when the loop last looked
  // The driver's sleep: a timerfd (CLOCK_MONOTONIC, absolute) set to
  // armed_ns_, both changed only with run_mutex_ held.
  int timer_fd_ = -1;
  static constexpr int64_t kUnarmed = INT64_MIN;
  int64_t armed_ns_ = kUnarmed;
  std::exception_ptr error_;
  std::atomic<int64_t> by_driver_{0}, by_middleware_{0}, driver_rearmed_{0}, driver_idle_wakeups_{0},
      middleware_threads_{0}, setup_threads_{0};
  std::function<void()> thread_setup_;  // written once, before has_thread_setup_
  std::atomic<bool> has_thread_setup_{false};
};

// Whether this build can run loops as fibers (not under ASan/TSan, which
// would need Boost.Context built for them).
bool loop_fibers_supported();

}  // namespace sbw
