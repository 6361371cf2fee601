#pragma once
// Transports carry samples between components. The executor sees only
// Channel (publish the sample of a step, read the sample of a step) and the
// run lifecycle below. `local` (in-process, runtime/local_transport.h) and
// `dds` (components/dds/) implement it; docs/extending.md says how to add one.

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "runtime/run_outcome.h"
#include "runtime/topic_type.h"

namespace sbw {

using SteadyClock = std::chrono::steady_clock;

// A steady time point as nanoseconds since the clock's epoch (CLOCK_MONOTONIC
// on Linux: the miss log's and the publication stamps' clock).
inline int64_t steady_ns(SteadyClock::time_point t) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count();
}

// `seconds` as the steady clock's own duration (integral): a time point built
// from it compares exactly with another built the same way.
inline SteadyClock::duration steady_seconds(double seconds) {
  return std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(seconds));
}

// One topic's samples, type-erased (the ports cast to the topic's type; the
// executor has checked that producer and consumers agree on it).
class Channel {
 public:
  virtual ~Channel() = default;
  virtual const TopicType& type() const = 0;
  // Publishes a sample (header already stamped). False if it could not be sent (failure() says why).
  virtual bool publish(const void* sample) = 0;
  // The sample of exactly `step`, or nullptr if it is not (yet) available.
  // A blocking transport may wait for it; `local` never waits.
  virtual const void* read(int64_t step) = 0;
  // Real-time read: the sample of `step` if it arrives before `deadline`,
  // else the newest sample of a step <= `step` (held), else nullptr.
  virtual const void* read_newest(int64_t step, SteadyClock::time_point deadline) = 0;
  // Why the last publish or read failed (kind kNone if it simply was not there).
  virtual RunOutcome failure() const { return {}; }
  // Forgets every sample: the graph runs again from k = 0.
  virtual void reset() {}
};

// Counters a transport reports at the end of a process's run.
struct TransportStats {
  int64_t rejected_samples = 0;  // of another deployment, or with a non-finite field
  std::string first_rejection;
  // Samples of another run discarded where they arrived (dds/middleware.h):
  // another launch's on the same domain, or forged without this launch's nonce.
  int64_t foreign_samples_discarded = 0;
  std::string peer_failure;  // real time: the first failure a peer reported (the run went on)
  std::string middleware;    // what carried the samples ("fastdds", "cyclonedds"; "" in one process)
  // dds.step_on_receive: how often the step loop was resumed by the thread
  // that received a sample, and by the loop thread (-1: not a fiber).
  int64_t loop_resumes_on_receive = -1;
  int64_t loop_resumes_on_loop_thread = -1;
  // ... how often a receive thread that ran it moved the loop thread's timer sooner (no wake-up),
  int64_t loop_thread_rearmed = -1;
  // ... and how often the loop thread woke to find nothing to do (a wake-up spent for nothing).
  int64_t loop_thread_idle_wakeups = -1;
  // ... and how many threads other than the loop thread ran it.
  int64_t loop_receive_threads = -1;
  // ... and how many middleware threads were given the loop thread's
  // scheduling (real time: each that delivered a sample or ran the loop).
  int64_t loop_scheduled_receive_threads = -1;
  // Writes that blocked until readers acknowledged, over all data writers,
  // and the time they blocked (-1: the middleware does not count them).
  int64_t writes_throttled = -1;
  double seconds_throttled = 0;
  // dds.batch_writes: the samples the data writers wrote and the sends that
  // carried them - a writer flushed while it missed samples, one datagram per
  // reader (-1: the middleware does not hold writes back).
  int64_t batched_samples = -1;
  int64_t batch_sends = -1;
};

class Transport {
 public:
  virtual ~Transport() = default;
  virtual std::string name() const = 0;

  // One channel per topic; producer and consumers share it.
  virtual std::shared_ptr<Channel> open_channel(const std::string& topic, const TopicType& type) = 0;

  // The run lifecycle, in this order. The defaults are those of a transport
  // inside one process, which has no peers.
  // Waits (bounded) until every peer is there; a failed outcome names who is missing.
  virtual RunOutcome connect() { return {}; }
  // Real time: the release time of step 0, the same instant for every process.
  virtual SteadyClock::time_point agree_start_time(double delay_s) {
    return SteadyClock::now() + steady_seconds(delay_s);
  }
  // Around each step of this process: bound the lookahead, notice failed
  // peers. A false return stops the run with `failure`.
  virtual bool before_step(int64_t step, RunOutcome& failure) { return true; }
  virtual void after_step(int64_t step) {}
  // Runs the step loop (the executor's) and returns its outcome. A transport
  // may run it on other threads too (dds: on the thread that received the
  // sample the loop waits for), one at a time, switching only while the
  // loop waits inside the transport or in sleep_until().
  virtual RunOutcome drive(const std::function<RunOutcome()>& loop) { return loop(); }
  // `setup` is run once by each thread other than drive()'s caller, before it
  // first runs the loop (dds.step_on_receive: a receive thread): the loop
  // thread's real-time scheduling then applies to every thread that steps.
  virtual void set_loop_thread_setup(std::function<void()> setup) {}
  // Real time, in the loop: returns at `t` (the release of a step).
  virtual void sleep_until(SteadyClock::time_point t) { std::this_thread::sleep_until(t); }
  // Announces how this process ended and waits (bounded) until its samples are delivered.
  virtual void finish(const RunOutcome& outcome) {}
  // Forgets every sample of every channel: the graph runs again from k = 0.
  virtual void reset() {}
  virtual TransportStats stats() const { return {}; }
};

}  // namespace sbw
