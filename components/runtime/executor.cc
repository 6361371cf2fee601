#include "runtime/executor.h"

#include <fmt/format.h>

#include <algorithm>

#include <thread>

#include "runtime/step.h"

namespace sbw {

Executor::Executor(std::vector<ScheduledComponent> components, Transport& transport, RunIdentity identity,
                   const std::map<std::string, RemoteProducer>& remote)
    : nodes_(wire_graph(std::move(components), transport, identity, remote)),
      identity_(identity),
      transport_(transport) {}

std::vector<std::string> Executor::order() const {
  std::vector<std::string> names;
  for (const GraphNode& n : nodes_) names.push_back(n.component().name());
  return names;
}

Component* Executor::find(const std::string& name) const {
  for (const GraphNode& n : nodes_)
    if (n.component().name() == name) return &n.component();
  return nullptr;
}

template <class Mode, class Release>
RunOutcome Executor::run_steps(int64_t steps, const std::vector<GraphNode*>& order, Mode& mode, const Release& release,
                               const std::atomic<bool>* stop) {
  for (RunObserver* o : observers_) o->run_started(steps);
  RunOutcome outcome;
  for (int64_t k = 0; k < steps; ++k) {
    if (stop != nullptr && stop->load()) {
      outcome = RunOutcome::failure(FailureKind::kInterrupted, k, "",
                                    fmt::format("step {}: interrupted (stop requested)", k));
      break;
    }
    if (!transport_.before_step(k, outcome)) {
      outcome.step = k;
      outcome.steps_completed = k;
      outcome.message = fmt::format("step {}: {}", k, outcome.message);
      break;
    }
    release(k);
    bool ok = true;
    for (GraphNode* node : order)
      if (!(ok = step_once(*node, k, identity_.period_ns, mode, outcome))) break;
    if (!ok) break;
    outcome.steps_completed = k + 1;
    transport_.after_step(k);
    for (RunObserver* o : observers_) o->step_complete(k);
  }
  for (GraphNode& node : nodes_) {
    const StepStatus finished = node.component().finish();
    if (!finished.is_ok() && outcome.completed())
      outcome = RunOutcome::failure(FailureKind::kFinishFailed, outcome.steps_completed, node.component().name(),
                                    finished.message);
  }
  if (!outcome.completed() && outcome.kind == FailureKind::kFinishFailed) outcome.step = -1;
  for (RunObserver* o : observers_) o->run_finished(outcome);
  return outcome;
}

RunOutcome Executor::start_components() {
  for (GraphNode& node : nodes_) {
    try {
      node.component().start();
    } catch (const std::exception& e) {
      for (GraphNode& n : nodes_) n.component().finish();
      return RunOutcome::failure(FailureKind::kStartup, -1, node.component().name(), e.what());
    }
  }
  return {};
}

RunOutcome Executor::run(int64_t steps, const std::atomic<bool>* stop) {
  if (RunOutcome started = start_components(); !started.completed()) return started;
  LockstepMode mode;
  std::vector<GraphNode*> order;
  for (GraphNode& node : nodes_) order.push_back(&node);
  return transport_.drive([&] {
    return run_steps(
        steps, order, mode, [](int64_t) {}, stop);
  });
}

namespace {

RealtimePolicy policy_of(const GraphNode& node, const RealtimeOptions& options) {
  const auto p = options.policies.find(node.component().name());
  return p == options.policies.end() ? RealtimePolicy{} : p->second;
}

// realtime.pause_after_us of a process: the first of its components that
// pauses (counted as the one that paused) and the smallest of their limits.
struct PauseLimit {
  std::string component;
  int64_t after_us = 0;
};
PauseLimit pause_limit_of(const std::vector<GraphNode*>& order, const RealtimeOptions& options) {
  PauseLimit limit;
  for (GraphNode* node : order) {
    const int64_t after = policy_of(*node, options).pause_after_us;
    if (after <= 0) continue;
    if (limit.component.empty()) limit.component = node->component().name();
    limit.after_us = limit.after_us == 0 ? after : std::min(limit.after_us, after);
  }
  return limit;
}

bool wakes_by_input(const GraphNode& node, const RealtimeOptions& options) {
  const RealtimePolicy p = policy_of(node, options);
  return p.wake == RealtimePolicy::Wake::kInput && p.offset_us == 0;
}

bool reads_from(const GraphNode& reader, const GraphNode& producer) {
  return std::any_of(reader.inputs.begin(), reader.inputs.end(),
                     [&](const WiredInput& in) { return in.producer == producer.component().name(); });
}

bool read_elsewhere(const GraphNode& node, const RealtimeOptions& options) {
  const std::vector<OutputPortBase*>& outs = node.component().outputs();
  return std::any_of(outs.begin(), outs.end(),
                     [&](const OutputPortBase* out) { return options.topics_read_elsewhere.count(out->topic()) > 0; });
}

}  // namespace

RunOutcome Executor::run_realtime(int64_t steps, const RealtimeOptions& options,
                                  std::map<std::string, ComponentTiming>& timing, const std::atomic<bool>* stop) {
  if (RunOutcome started = start_components(); !started.completed()) return started;
  for (GraphNode& node : nodes_) {
    for (OutputPortBase* out : node.component().outputs()) out->set_keep_previous(true);
    ComponentTiming& t = timing[node.component().name()];
    t.compute_us.reserve(static_cast<std::size_t>(steps / node.scheduled.every + 1));
    t.input_age_us.reserve(static_cast<std::size_t>(steps / node.scheduled.every + 1));
  }
  RealtimeMode mode(options, identity_.period_ns, timing);
  const std::vector<GraphNode*> order = realtime_order(options);
  const bool woken_by_input = !order.empty() && waits_for_a_remote_input(*order.front(), options);
  const PauseLimit pause = pause_limit_of(order, options);
  const RunOutcome outcome = transport_.drive([&] {
    return run_steps(
        steps, order, mode,
        [&](int64_t k) {
          mode.release(k);
          if (!woken_by_input) transport_.sleep_until(mode.release_time());  // absolute: no drift
          if (options.pause_shift_ns == nullptr) return;
          const SteadyClock::time_point released = mode.release_time();
          int64_t paused_ns = 0;
          if (!pause.component.empty() && mode.pause_if_late(k, std::chrono::microseconds(pause.after_us), paused_ns)) {
            ComponentTiming& t = timing[pause.component];
            ++t.pauses;
            t.paused_ns += paused_ns;
          }
          // A pause, ours or another process's while this one slept, moved the release later.
          mode.release(k);
          if (!woken_by_input && mode.release_time() != released) transport_.sleep_until(mode.release_time());
        },
        stop);
  });
  for (GraphNode& node : nodes_) timing[node.component().name()].release_shifts = mode.release_shifts();
  return outcome;
}

bool Executor::waits_for_a_remote_input(const GraphNode& node, const RealtimeOptions& options) const {
  if (node.scheduled.every != 1 || !wakes_by_input(node, options)) return false;
  // Same step, every step (a slower producer's sample of an earlier step would
  // be there already: the step would run before its release), from another
  // process (a producer here runs after the release, in this loop).
  for (const WiredInput& in : node.inputs) {
    if (in.port->delay() != Delay::kSameStep || in.producer_every != 1) continue;
    const bool here = std::any_of(nodes_.begin(), nodes_.end(),
                                  [&](const GraphNode& n) { return n.component().name() == in.producer; });
    if (!here) return true;
  }
  return false;
}

std::vector<GraphNode*> Executor::realtime_order(const RealtimeOptions& options) {
  std::vector<GraphNode*> order;
  for (GraphNode& node : nodes_) order.push_back(&node);
  // The first component that waits for another process's sample of the step
  // may go first if it reads nothing from the ones ahead of it and they are
  // free to step later in the period: they wake by input too, and no live
  // process elsewhere reads them (one that did could be the sample's own
  // producer, waiting for them: a deadlock until the timeout). Their inputs
  // and outputs are the same in any order; only when in the period they run
  // changes. The ECU of paper-hil.yaml (reference, observer, ...) is then
  // woken by the measurement instead of at each release for the reference.
  for (std::size_t j = 0; j < order.size(); ++j) {
    if (!waits_for_a_remote_input(*order[j], options)) continue;
    for (std::size_t i = 0; i < j; ++i)
      if (reads_from(*order[j], *order[i]) || !wakes_by_input(*order[i], options) || read_elsewhere(*order[i], options))
        return order;
    std::rotate(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(j),
                order.begin() + static_cast<std::ptrdiff_t>(j) + 1);
    break;
  }
  return order;
}

bool Executor::attach_delivery_fault(const std::string& component, const std::string& port, const std::string& fault,
                                     std::unique_ptr<SampleManipulator> manipulator) {
  for (GraphNode& node : nodes_) {
    if (node.component().name() != component) continue;
    for (WiredInput& in : node.inputs) {
      if (in.port->name() != port) continue;
      if (!in.faults) in.faults = std::make_shared<DeliveryChain>(in.port->type());
      in.faults->add(fault, std::move(manipulator));
      return true;
    }
  }
  return false;
}

void Executor::attach_timing_fault(const std::string& component, std::shared_ptr<TimingEffect> effect) {
  for (GraphNode& node : nodes_)
    if (node.component().name() == component) node.timing_faults.push_back(std::move(effect));
}

std::map<std::string, int64_t> Executor::fault_events() const {
  std::map<std::string, int64_t> out;
  for (const GraphNode& node : nodes_)
    for (const WiredInput& in : node.inputs)
      if (in.faults)
        for (const auto& [name, n] : in.faults->events()) out[name] += n;
  return out;
}

void Executor::reset() {
  transport_.reset();
  for (GraphNode& node : nodes_) {
    for (WiredInput& in : node.inputs)
      if (in.faults) in.faults->reset();
    Component& c = node.component();
    for (InputPortBase* in : c.inputs()) in->reset();
    for (OutputPortBase* out : c.outputs()) out->reset();
    c.reset();
  }
}

RunResults Executor::results() const {
  RunResults r;
  for (const GraphNode& node : nodes_) node.component().write_results(r);
  return r;
}

}  // namespace sbw
