#pragma once
// The step loop of a DDS process as a fiber that the thread which received
// its input resumes (dds.step_on_receive, on by default).
//
// Why: with the loop in a thread of its own, every sample costs two
// wake-ups - the middleware's receive thread, then the loop thread it
// signals. Measured on this VM (Cyclone DDS ping-pong round trip): 55-70 us
// our loop, 33 us ddsperf with a wait set, 15 us ddsperf answering from its
// receive thread. Here the receive thread runs the step itself when a sample
// arrives while the loop waits for one: one wake-up per hop.
//
// Who runs the loop: one thread at a time (whoever holds run_mutex_), until
// the loop waits again (wait_for_samples, sleep_until); then it returns to
// that thread. The driver - the thread that called run() - resumes it for
// timeouts and release times, so timer wake-ups stay on the loop thread
// (its real-time priority and CPUs). A middleware callback never blocks:
// if another thread runs the loop, it only counts the arrival and that
// thread looks again before it lets go.
//
// The loop's code does not know which thread it is on; nothing in it may
// keep a thread's identity across a wait. The compiler may: glibc declares
// pthread_self() and errno's address const, so a function that asks before
// and after a wait can be given the old thread's answer (measured: an
// inlined in_loop() did). in_loop() is therefore out of line.

#include <atomic>
#include <condition_variable>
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

  // Run once by each middleware thread before it first runs the loop (the
  // loop thread's scheduling for the threads that step). Before run().
  void set_thread_setup(std::function<void()> setup) { thread_setup_ = std::move(setup); }

  // From a middleware thread: samples arrived (they can be taken now).
  void samples_arrived();

  // True if the calling code runs inside the loop (on whatever thread).
  bool in_loop() const;
  // Inside the loop: returns when samples may have arrived since the loop
  // last looked, or at `until` - possibly on another thread.
  void wait_for_samples(SteadyClock::time_point until);
  // Inside the loop: returns at `t`, on the driver thread.
  void sleep_until(SteadyClock::time_point t);

  // How often the loop was resumed by the driver and by middleware threads,
  // and how often a middleware thread that ran it woke the driver to re-arm
  // its timer sooner (each a wake-up of the driver thread: in real time it
  // should be rare, the loop's next release being the time the driver
  // already sleeps until).
  struct Resumes {
    int64_t by_driver = 0;
    int64_t by_middleware = 0;
    int64_t driver_rearmed = 0;
    int64_t middleware_threads = 0;  // distinct middleware threads that ran the loop
  };
  Resumes resumes() const {
    return {by_driver_.load(), by_middleware_.load(), driver_rearmed_.load(), middleware_threads_.load()};
  }

 private:
  enum class Wait : int { kIdle, kStart, kRunning, kSamples, kTime, kDone };
  bool due(Wait w, bool driver) const;
  void try_resume(bool driver);
  void first_run_on_this_thread();
  void suspend(Wait w, SteadyClock::time_point until);
  void wake_driver();

  struct Context;                    // the fiber and the context that resumed it (Boost.Context)
  std::unique_ptr<Context> context_;
  const uint64_t id_;                // unique per fiber of the process (first_run_on_this_thread)
  std::mutex run_mutex_;             // held by the thread running the loop
  std::atomic<std::thread::id> runner_{};
  std::atomic<Wait> wait_{Wait::kIdle};
  std::atomic<int64_t> until_ns_{0};        // when the loop wants to run again at the latest
  std::atomic<uint64_t> arrivals_{0};       // samples_arrived() calls
  std::atomic<uint64_t> seen_arrivals_{0};  // arrivals_ when the loop last looked
  // The driver's sleep: until armed_ns_ or a wake_driver().
  std::mutex driver_mutex_;
  std::condition_variable driver_cv_;
  bool driver_woken_ = false;
  static constexpr int64_t kArming = INT64_MIN;
  std::atomic<int64_t> armed_ns_{kArming};
  std::exception_ptr error_;
  std::atomic<int64_t> by_driver_{0}, by_middleware_{0}, driver_rearmed_{0}, middleware_threads_{0};
  std::function<void()> thread_setup_;
};

// Whether this build can run loops as fibers (not under ASan/TSan, which
// would need Boost.Context built for them).
bool loop_fibers_supported();

}  // namespace sbw
