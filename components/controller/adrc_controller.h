#pragma once
// adrc_controller: linear active disturbance rejection control (Gao's
// bandwidth parameterisation), a robust baseline beside the paper's controller
// (docs/reproduction/README.md).
//
// Ports
// | port        | dir | topic       | type            | timing |
// |-------------|-----|-------------|-----------------|--------|
// | reference   | in  | reference   | Reference       | same step: y_d, y_d', y_d'' |
// | measurement | in  | measurement | Measurement     | same step |
// | command     | out | command     | ActuatorCommand | every step: u_m |
//
// Model: y'' = f(x, d, faults) + b0 u, b0 = h_bar; the total disturbance f
// is estimated by the extended state observer (ESO):
//   z1' = z2 + 3 w_o (y - z1),  z2' = z3 + 3 w_o^2 (y - z1) + b0 u,  z3' = w_o^3 (y - z1)
//   u0  = w_c^2 (y_d - z1) + 2 w_c (y_d' - z2) + y_d''
//   u_m = sat((u0 - z3) / b0, +-u_max)
// The ESO integrates its own command over each period by `eso_substeps`
// explicit Euler steps (w_o T = 0.16 at the defaults: stable).
//
// missed_inputs: predict (default) - a step without a new measurement
// (runtime/missed_inputs.h) uses y = z1 + (y - z1) of the last step that had
// one, a step without a new reference carries it along its derivatives;
// reuse: the old samples as they are. The
// same bits whenever every sample arrives (docs/faults.md, "Missed samples").

#include <string>

#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/missed_inputs.h"
#include "runtime/registry.h"

namespace sbw {

class AdrcController final : public Component {
 public:
  struct Params {
    double b0 = 20.0 / 5.6;              // control gain h_bar [rad/s^2 per N m]
    double controller_bandwidth = 40.0;  // w_c [rad/s]
    double observer_bandwidth = 160.0;   // w_o [rad/s]
    int64_t eso_substeps = 10;
    double torque_limit = 0.0;                            // [N m]; 0 = none
    MissedInputs missed_inputs = MissedInputs::kPredict;  // predict | reuse: inputs without a new sample this step

    template <class V>
    void visit(V& v) {
      v("b0", b0, positive());
      v("controller_bandwidth", controller_bandwidth, positive());
      v("observer_bandwidth", observer_bandwidth, positive());
      v("eso_substeps", eso_substeps, int_between(1, 10000));
      v("torque_limit", torque_limit, non_negative());
      v("missed_inputs", missed_inputs);
    }
  };

  AdrcController(std::string name, const Params& params, const BuildContext& ctx);
  StepStatus step(const StepContext& ctx) override;
  void reset() override;

 private:
  Params params_;
  bool first_ = true;
  double z1_ = 0, z2_ = 0, z3_ = 0;       // ESO: angle, rate, total disturbance
  MissedMeasurement missed_measurement_;  // missed_inputs
  MissedReference missed_reference_;
  InputPort<msg::Reference>& reference_ = declare_input<msg::Reference>("reference", Delay::kSameStep);
  InputPort<msg::Measurement>& measurement_ = declare_input<msg::Measurement>("measurement", Delay::kSameStep);
  OutputPort<msg::ActuatorCommand>& out_ = declare_output<msg::ActuatorCommand>("command");
};

}  // namespace sbw
