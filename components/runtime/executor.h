#pragma once
// The deterministic executor.
//
// Time is the integer step k of a base period; a component with `every = n`
// runs at k = 0, n, 2n, ... The executor wires the components (runtime/graph.h),
// and then, for each step, runs every component in order by the one step
// rule (runtime/step.h) and tells its observers. It never reads a clock in
// lockstep; in real time it releases step k at start + k T.

#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "runtime/component.h"
#include "runtime/graph.h"
#include "runtime/realtime.h"
#include "runtime/run_observer.h"
#include "runtime/run_outcome.h"
#include "runtime/transport.h"

namespace sbw {

class Executor {
 public:
  // Wires and orders the components (throws ConfigError, see wire_graph).
  Executor(std::vector<ScheduledComponent> components, Transport& transport, RunIdentity identity,
           const std::map<std::string, RemoteProducer>& remote = {});

  // Component names in execution order.
  std::vector<std::string> order() const;
  Component* find(const std::string& name) const;
  // Observers are called after each step and at the end; not owned.
  void add_observer(RunObserver* observer) { observers_.push_back(observer); }

  // Lockstep: runs steps 0 .. steps-1 (stops early on divergence or failure),
  // then finishes every component. `stop`, if given, is polled between steps
  // (signal handlers set it).
  RunOutcome run(int64_t steps, const std::atomic<bool>* stop = nullptr);

  // Real-time mode (HIL style): step k is released at start + k T on the
  // monotonic clock (absolute deadlines, no drift). Delayed inputs never wait
  // (the newest sample is held); same-step inputs wait until the component's
  // deadline at most. Late inputs, overruns and stale inputs are counted in
  // `timing` and handled by each component's RealtimePolicy. A process whose
  // first component waits for a same-step sample of another process skips
  // the sleep until the release (RealtimePolicy::wake); such a component
  // goes first when the ones ahead of it allow (realtime_order).
  RunOutcome run_realtime(int64_t steps, const RealtimeOptions& options, std::map<std::string, ComponentTiming>& timing,
                          const std::atomic<bool>* stop = nullptr);

  // Back to the state before step 0: every component, port and channel. The
  // same graph then runs again and gives the same bits as a fresh one.
  void reset();

  // What the components contribute to the run's results.
  RunResults results() const;

  // Faults (runtime/faults.h): a sensor or communication fault on the input
  // `port` of `component` (false if that input is not wired), a timing fault
  // on `component`'s steps (real time).
  bool attach_delivery_fault(const std::string& component, const std::string& port, const std::string& fault,
                             std::unique_ptr<SampleManipulator> manipulator);
  void attach_timing_fault(const std::string& component, std::shared_ptr<TimingEffect> effect);
  // Deliveries each fault changed, dropped or rejected, summed over its consumers.
  std::map<std::string, int64_t> fault_events() const;

 private:
  // Every component's start(); a failure names the component (and finishes those started).
  RunOutcome start_components();
  template <class Mode, class Release>
  RunOutcome run_steps(int64_t steps, const std::vector<GraphNode*>& order, Mode& mode, const Release& release,
                       const std::atomic<bool>* stop);
  // realtime.wake: input applies to `node`: its step waits for another process's sample of the step.
  bool waits_for_a_remote_input(const GraphNode& node, const RealtimeOptions& options) const;
  // The order steps run in, in real time: execution order, or with the first
  // component that waits for another process's sample moved ahead of those it
  // does not depend on (realtime.wake: input).
  std::vector<GraphNode*> realtime_order(const RealtimeOptions& options);

  std::vector<GraphNode> nodes_;  // in execution order
  RunIdentity identity_;
  Transport& transport_;
  std::vector<RunObserver*> observers_;
};

}  // namespace sbw
