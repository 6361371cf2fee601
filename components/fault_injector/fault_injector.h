#pragma once
// fault_injector: the intermittent actuator fault of eq. (6)-(7),
//   u(t) = eta(t) u_m(t) + u_k(t),  eta = eta_k on [t_k, t_{k+1}).
//
// Ports
// | port      | dir | topic     | type            | timing |
// |-----------|-----|-----------|-----------------|--------|
// | command   | in  | command   | ActuatorCommand | same step: u_m(k) |
// | actuation | out | actuation | Actuation       | every step: u(k), eta(k), u_k(k) |
//
// Fault windows are data: an explicit list of [start, end) windows, and/or
// the paper's pattern (section 5: eta = 0.8, u_k = 5 on [k T*, (k+1) T*),
// k = 1, 3, 5, ..., T* = 5 s). Outside any window eta = 1, u_k = 0.
// Windows must not overlap.

#include <vector>

#include "fault_injector/fault_schedule.h"
#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/registry.h"

namespace sbw {

class FaultInjectorComponent final : public Component {
 public:
  struct Params {
    std::vector<fault::Window> windows;
    fault::Intermittent intermittent;

    template <class V>
    void visit(V& v) {
      v("windows", windows);
      v("intermittent", intermittent);
    }
    void validate(const ConfigLocation& where) const;
  };

  FaultInjectorComponent(std::string name, const Params& params, const BuildContext& ctx);
  StepStatus step(const StepContext& ctx) override;
  void reset() override {}  // the schedule is a function of the step

 private:
  fault::Schedule schedule_;
  int64_t period_ns_;
  // Fail-safe (real time, stale input): u_m = 0, so u = u_k.
  InputPort<msg::ActuatorCommand>& command_ = declare_input<msg::ActuatorCommand>(
      "command", Delay::kSameStep, msg::ActuatorCommand{}, WhenStale::kFailSafe);
  OutputPort<msg::Actuation>& out_ = declare_output<msg::Actuation>("actuation");
};

}  // namespace sbw
