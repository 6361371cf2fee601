#pragma once
// Drives one component alone: the test publishes its inputs for a step and
// steps it by the executor's own step rule (runtime/step.h: same-step inputs
// at k, delayed at k-1, `every`, the finiteness check, publish failures),
// then reads its outputs.

#include <memory>
#include <stdexcept>
#include <string>

#include "runtime/component.h"
#include "runtime/local_transport.h"
#include "runtime/step.h"

namespace sbw::testing {

class ComponentHarness {
 public:
  explicit ComponentHarness(std::unique_ptr<Component> component, int64_t period_ns = 1'000'000, int64_t every = 1)
      : period_ns_(period_ns) {
    node_.scheduled = ScheduledComponent{std::move(component), every};
    Component& c = *node_.scheduled.component;
    for (InputPortBase* in : c.inputs()) {
      in->bind(transport_.open_channel(in->topic(), in->type()));
      node_.inputs.push_back(WiredInput{in, 1, "test"});
    }
    for (OutputPortBase* out : c.outputs())
      out->bind(transport_.open_channel(out->topic(), out->type()), 1, c.name(), 1);
    c.seal();
  }

  // Publishes `sample` as the producer's sample of `step` on the topic of input `port`.
  template <class T>
  void feed(const std::string& port, int64_t step, T sample) {
    for (InputPortBase* in : component().inputs()) {
      if (in->name() != port) continue;
      sample.header().step(step);
      transport_.open_channel(in->topic(), topic_type<T>())->publish(&sample);
      return;
    }
    throw std::runtime_error("no input port " + port);
  }

  // Steps the component as the executor would; throws if an input was not fed
  // or an output could not be published (non-finite), returns the step's status.
  StepStatus step(int64_t k) {
    RunOutcome o;
    if (step_once(node_, k, period_ns_, mode_, o)) return StepStatus::ok();
    if (o.kind == FailureKind::kDiverged) return StepStatus::diverged(o.message);
    if (o.kind == FailureKind::kStepFailed) return StepStatus::failed(o.message);
    throw std::runtime_error("harness: " + o.message);
  }

  template <class T>
  const T& output(const std::string& port) {
    for (OutputPortBase* out : component().outputs())
      if (out->name() == port) {
        if (!out->type().same_as(topic_type<T>())) throw std::runtime_error("output " + port + " has another type");
        return static_cast<OutputPort<T>*>(out)->sample();
      }
    throw std::runtime_error("no output port " + port);
  }

  Component& component() { return *node_.scheduled.component; }

 private:
  LocalTransport transport_;
  GraphNode node_;
  LockstepMode mode_;
  int64_t period_ns_;
};

// Steps a controller that reads `reference` and `measurement` (PID, ADRC)
// with y_d and y, and returns its u_m.
inline double step_tracking_controller(ComponentHarness& h, int64_t k, double y_d, double y) {
  msg::Reference r;
  r.y_d(y_d);
  r.mu(1);
  msg::Measurement m;
  m.y(y);
  h.feed("reference", k, r);
  h.feed("measurement", k, m);
  const StepStatus s = h.step(k);
  if (!s.is_ok()) throw std::runtime_error("controller step failed: " + s.message);
  return h.output<msg::ActuatorCommand>("command").u_m();
}

}  // namespace sbw::testing
