#pragma once
// The deterministic lockstep executor.
//
// Time is the integer step k of a base period; a component with `every = n`
// runs at k = 0, n, 2n, ... The executor wires ports by topic name, orders
// components so that every same-step producer runs before its consumers (a
// cycle is rejected with the names on it), and then, for each step, fetches
// each component's inputs (same-step: producer step k; delayed: k-1; from a
// slower producer: its last release), calls step(), stamps and checks the
// outputs, and publishes them. It never reads a clock.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "runtime/component.h"
#include "runtime/transport.h"

namespace sbw {

struct ScheduledComponent {
  std::unique_ptr<Component> component;
  int64_t every = 1;  // runs every `every` base steps
};

struct RunIdentity {
  uint64_t run_id = 0;
  uint64_t deployment_hash = 0;
  int64_t period_ns = 1'000'000;
};

// A topic produced by a component of another process (distributed runs).
struct RemoteProducer {
  std::string component;
  int64_t every = 1;
};

// Real-time mode: what a component does when it misses its deadline, and
// when an input has not been updated for too long.
struct RealtimePolicy {
  // publish: the late result goes out anyway (counted); hold: the last
  // output is repeated instead; fail_safe: all-zero output; abort: stop.
  enum class Overrun { kPublish, kHold, kFailSafe, kAbort } overrun = Overrun::kPublish;
  int64_t stale_limit = 50;  // steps: an input with a fail-safe older than this is replaced by it
};

struct RealtimeOptions {
  std::chrono::steady_clock::time_point start;      // release time of step 0
  std::map<std::string, RealtimePolicy> policies;   // by component name (absent: defaults)
};

// Per-component real-time measurements.
struct ComponentTiming {
  std::vector<float> compute_us;    // duration of step()
  std::vector<float> input_age_us;  // oldest input at use: now - its publication time
  int64_t steps = 0;
  int64_t deadline_misses = 0;      // steps where an input needed for this step was late (held)
  int64_t overruns = 0;             // steps that finished after their deadline
  int64_t stale_steps = 0;          // steps that used a fail-safe input
  std::string first_stale;          // which input went stale first, from whom, at which step
};

struct RunOutcome {
  enum class Code { kCompleted, kDiverged, kFailed } code = Code::kCompleted;
  int64_t steps_completed = 0;  // steps 0 .. steps_completed-1 ran fully
  std::string component;        // who stopped the run (empty if completed)
  std::string message;
  bool completed() const { return code == Code::kCompleted; }
};

// "completed", "diverged" or "failed" (summary.json), and back.
const char* outcome_code_name(RunOutcome::Code code);
RunOutcome::Code outcome_code_of(const std::string& name);

class Executor {
 public:
  // Wires and orders the components; throws ConfigError on a missing or
  // duplicate producer, a type mismatch, or a same-step cycle. Topics in
  // `remote` are produced in another process and read through the transport.
  Executor(std::vector<ScheduledComponent> components, Transport& transport, RunIdentity identity,
           const std::map<std::string, RemoteProducer>& remote = {});

  // Component names in execution order.
  std::vector<std::string> order() const;
  Component* find(const std::string& name) const;

  // Runs steps 0 .. steps-1 (stops early on divergence or failure), then
  // calls finish() on every component. `progress(k)` is called every
  // `progress_every` steps if given.
  // `stop`, if given, is polled between steps (signal handlers set it).
  RunOutcome run(int64_t steps, const std::function<void(int64_t)>& progress = {}, int64_t progress_every = 0,
                 const std::atomic<bool>* stop = nullptr);

  // Real-time mode (HIL style): step k is released at start + k T on the
  // monotonic clock (absolute deadlines, no drift). Delayed inputs never wait
  // (the newest sample is held); same-step inputs wait until the component's
  // deadline at most. Late inputs, overruns and stale inputs are counted in
  // `timing` and handled by each component's RealtimePolicy.
  RunOutcome run_realtime(int64_t steps, const RealtimeOptions& options,
                          std::map<std::string, ComponentTiming>& timing,
                          const std::function<void(int64_t)>& progress = {}, int64_t progress_every = 0,
                          const std::atomic<bool>* stop = nullptr);

 private:
  struct Input {
    InputPortBase* port;
    int64_t producer_every;
    std::string producer;
    ChannelBase* channel;
  };
  struct Node {
    ScheduledComponent scheduled;
    std::vector<Input> inputs;
  };

  // Before step k: stop requested or transport refusal; a completed outcome otherwise.
  RunOutcome begin_step(int64_t k, const std::atomic<bool>* stop);
  void end_step(int64_t k, RunOutcome& outcome, const std::function<void(int64_t)>& progress, int64_t progress_every);
  static RunOutcome step_failure(const Component& c, const StepContext& ctx, const StepStatus& status);
  // Stamps, checks and publishes the outputs of a step; a completed outcome if all went out.
  static RunOutcome publish_outputs(Component& c, const StepContext& ctx, int64_t publish_time_ns);

  std::vector<Node> nodes_;  // in execution order
  RunIdentity identity_;
  Transport& transport_;
};

}  // namespace sbw
