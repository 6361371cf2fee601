#pragma once
// Drives one component alone: the test publishes its inputs for a step,
// steps it exactly as the executor would (same-step inputs at k, delayed at
// k-1), and reads its outputs.

#include <memory>
#include <stdexcept>
#include <string>

#include "runtime/component.h"
#include "runtime/local_transport.h"

namespace sbw::testing {

class ComponentHarness {
 public:
  explicit ComponentHarness(std::unique_ptr<Component> component, int64_t period_ns = 1'000'000)
      : component_(std::move(component)), period_ns_(period_ns) {
    for (InputPortBase* in : component_->inputs()) in->bind(transport_.open_channel(in->topic(), in->kind()));
    for (OutputPortBase* out : component_->outputs())
      out->bind(transport_.open_channel(out->topic(), out->kind()), 1, component_->name(), 1);
  }

  // Publishes `sample` as the producer's sample of `step` on the topic of input `port`.
  template <class T>
  void feed(const std::string& port, int64_t step, T sample) {
    for (InputPortBase* in : component_->inputs()) {
      if (in->name() != port) continue;
      sample.header().step(step);
      transport_.open<T>(in->topic())->publish(sample);
      return;
    }
    throw std::runtime_error("no input port " + port);
  }

  StepStatus step(int64_t k) {
    for (InputPortBase* in : component_->inputs()) {
      const int64_t want = in->delay() == Delay::kSameStep ? k : k - 1;
      if (!in->fetch(want)) throw std::runtime_error("harness: input " + in->name() + " not fed for step " + std::to_string(want));
    }
    StepContext ctx{k, static_cast<double>(k * period_ns_) * 1e-9, static_cast<double>(period_ns_) * 1e-9};
    StepStatus s = component_->step(ctx);
    if (s.is_ok())
      for (OutputPortBase* out : component_->outputs()) {
        out->stamp(k);
        out->publish();
      }
    return s;
  }

  template <class T>
  const T& output(const std::string& port) {
    for (OutputPortBase* out : component_->outputs())
      if (out->name() == port) return static_cast<OutputPort<T>*>(out)->sample();
    throw std::runtime_error("no output port " + port);
  }

  Component& component() { return *component_; }

 private:
  LocalTransport transport_;
  std::unique_ptr<Component> component_;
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
