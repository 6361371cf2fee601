#pragma once
// fault_injector: the actuator between the controller's command and the
// plant. It applies the actuator faults of the deployment's `faults:` whose
// target is its output topic (runtime/faults.h, faults/actuator_faults.h):
//   u = eta u_m + u_k   (eq. 6; eta, u_k from the affine kinds, 1 and 0 without a fault)
// then the other kinds (stuck, total loss, saturation) in declaration order.
// The paper's intermittent fault (section 5: eta = 0.8, u_k = 5 N m on
// [5, 10), [15, 20), [25, 30) s) is
//   faults: {paper: {kind: actuator.effectiveness, target: actuation,
//                    schedule: {periodic: {period: 10, duty: 0.5, phase: 5}}, params: {eta: 0.8, u_k: 5}}}
//
// Ports
// | port      | dir | topic     | type            | timing |
// |-----------|-----|-----------|-----------------|--------|
// | command   | in  | command   | ActuatorCommand | same step: u_m(k); fail-safe u_m = 0 when stale |
// | actuation | out | actuation | Actuation       | every step: u(k), eta(k), u_k(k) |

#include <memory>
#include <vector>

#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/fault_set.h"
#include "runtime/registry.h"

namespace sbw {

class FaultInjectorComponent final : public Component {
 public:
  struct Params {
    template <class V>
    void visit(V&) {}
  };

  FaultInjectorComponent(std::string name, const Params& params, const BuildContext& ctx);
  StepStatus step(const StepContext& ctx) override;
  void reset() override;

 private:
  struct Applied {
    const FaultInstance* fault;
    std::unique_ptr<ActuatorEffect> effect;
    double stuck_value = 0;  // u of the step before the current window (actuator.stuck)
    double level = 0;        // this step's
    int64_t onset = 0;
  };
  std::shared_ptr<const FaultSet> faults_;  // owns the instances `applied_` points to
  std::vector<Applied> applied_;
  double previous_u_ = 0;
  // Fail-safe (real time, stale input): u_m = 0, so u = u_k.
  InputPort<msg::ActuatorCommand>& command_ =
      declare_input<msg::ActuatorCommand>("command", Delay::kSameStep, msg::ActuatorCommand{}, WhenStale::kFailSafe);
  OutputPort<msg::Actuation>& out_ = declare_output<msg::Actuation>("actuation");
};

}  // namespace sbw
