#pragma once
// Real-time mode (HIL style): what a component does when it misses its
// deadline or an input goes stale, and what is measured per component.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "runtime/config.h"

namespace sbw {

struct RealtimePolicy {
  // publish: the late result goes out anyway (counted); repeat: the last
  // output is published again instead; fail_safe: all-zero output; abort: stop.
  enum class Overrun { kPublish, kRepeat, kFailSafe, kAbort } overrun = Overrun::kPublish;
  int64_t stale_limit = 50;  // steps: an input with a fail-safe older than this is replaced by it
  // Scheduling of the thread that steps the component (host/realtime_scheduling.h),
  // applied at process start in mode realtime. For a process of several
  // components: the highest priority, the union of the CPUs, any lock_memory
  // or required of its members.
  int64_t priority = 0;       // SCHED_FIFO priority 1-99; 0: the default (SCHED_OTHER)
  std::vector<int64_t> cpus;  // the CPUs it may run on; empty: any
  bool lock_memory = false;   // mlockall: no page fault on the loop after start
  bool required = false;      // without the privilege: an error, not a warning
  // sbw launch: its process releases step k at t0 + k T + offset (the
  // smallest offset of the process's components), so a process that only
  // needs samples produced earlier in the period (the recorder) is woken
  // once, when they are there, rather than at t0 + k T and then for each
  // sample. In one process (sbw run) every component shares one release.
  int64_t offset_us = 0;
  // How long after its release the component waits for a delayed input's
  // sample of the step before (the plant for the torque of step k-1), which
  // the chain may deliver a little late; 0: not at all - the sample it has
  // at the release is used, and a late one is held for a whole period.
  int64_t delayed_wait_us = 0;
  // What wakes the process for a step (sbw launch; the first component of
  // the process in execution order decides). input: when that component
  // waits for a same-step input of the step from another process anyway -
  // every step, from a producer at the same rate - the process goes
  // straight to that wait instead of sleeping until its release first: the
  // sample cannot come before the producer's release, which is ours, so
  // nothing runs sooner, and the process is not woken at its release only
  // to wait again. release: always sleep until the release (t0 + k T +
  // offset). A non-zero offset_us keeps the release. The first component
  // that waits so steps first when those ahead of it allow
  // (Executor::realtime_order): the ECU's observer before its reference.
  enum class Wake { kRelease, kInput } wake = Wake::kInput;
  // The longest the host's CPUs may take to leave their idle state, held
  // for the process's run (a PM QoS request on /dev/cpu_dma_latency, the
  // smallest of all requests on the host applies to every CPU; root). 0:
  // an idle CPU polls instead of halting, so a thread woken on it runs at
  // once - what cyclictest asks for by default. -1: no request (the
  // host's idle policy; a halted vCPU can take tens of microseconds).
  int64_t cpu_dma_latency_us = -1;
  // A simulated plant's world stops when its simulation is held up. A
  // component whose step begins more than this late (a stall of its
  // process, or of the whole loop) moves every release of the run later by
  // the whole periods it is behind, instead of running those steps back to
  // back on missed inputs: the run pauses, and says so (pauses, paused_ns).
  // 0: never; it catches up. On one host (RealtimeOptions::pause_shift_ns).
  int64_t pause_after_us = 0;
};

template <>
struct EnumNames<RealtimePolicy::Overrun> {
  static constexpr std::pair<RealtimePolicy::Overrun, const char*> values[] = {
      {RealtimePolicy::Overrun::kPublish, "publish"},
      {RealtimePolicy::Overrun::kRepeat, "repeat"},
      {RealtimePolicy::Overrun::kFailSafe, "fail_safe"},
      {RealtimePolicy::Overrun::kAbort, "abort"}};
};
template <>
struct EnumNames<RealtimePolicy::Wake> {
  static constexpr std::pair<RealtimePolicy::Wake, const char*> values[] = {
      {RealtimePolicy::Wake::kInput, "input"}, {RealtimePolicy::Wake::kRelease, "release"}};
};

struct RealtimeOptions {
  std::chrono::steady_clock::time_point start;     // release time of step 0
  std::map<std::string, RealtimePolicy> policies;  // by component name (absent: defaults)
  // This process's topics that a live process elsewhere reads (sbw launch):
  // their producers step at their place in the order (Executor::realtime_order).
  std::set<std::string> topics_read_elsewhere;
  // How much later than start + k T every release of the run is, after its
  // pauses (realtime.pause_after_us): shared by the run's processes on this
  // host (launch/pause_clock.h). nullptr: no component pauses.
  std::atomic<int64_t>* pause_shift_ns = nullptr;
};

// Per-component real-time measurements.
struct ComponentTiming {
  std::vector<float> compute_us;    // duration of step()
  std::vector<float> input_age_us;  // oldest input at use: now - its publication time
  int64_t steps = 0;
  int64_t deadline_misses = 0;      // steps where an input needed for this step was late (held)
  int64_t overruns = 0;             // steps that finished after their deadline
  int64_t stale_steps = 0;          // steps that used a fail-safe input
  int64_t skipped_steps = 0;        // steps a timing fault skipped
  int64_t stale_skipped_steps = 0;  // steps skipped because a WhenStale::kSkipStep input was not of this step
  int64_t injected_steps = 0;       // steps a timing fault added compute time to
  // Steps whose delayed input of the step was published after the release and
  // still used: it came within realtime.delayed_wait_us (or before a late
  // start of the step). Without the wait each would have been a deadline miss.
  int64_t delayed_inputs_waited = 0;
  std::string first_stale;  // which input went stale first, from whom, at which step
  // Which steps: the deadline misses and the overruns above, in step order,
  // for the miss log (run/miss_log.h) that matches them to the machine's
  // late wake-ups. A step index is a time: step k was released at start + k T.
  std::vector<int64_t> missed_steps, overrun_steps;
  // Pauses this component made (realtime.pause_after_us), and how long.
  int64_t pauses = 0, paused_ns = 0;
  // From which step the releases moved later, and by how much in all (every
  // component of a process that saw a pause, whoever made it): step k was
  // released at start + k T + the shift of the last entry at or before k.
  std::vector<std::pair<int64_t, int64_t>> release_shifts;
};

}  // namespace sbw
