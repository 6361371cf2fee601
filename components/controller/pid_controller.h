#pragma once
// pid_controller: baseline PID on the measured steering angle, for comparison
// with the paper's controller on the same loop (docs/reproduction/README.md).
//
// Ports
// | port        | dir | topic       | type            | timing |
// |-------------|-----|-------------|-----------------|--------|
// | reference   | in  | reference   | Reference       | same step |
// | measurement | in  | measurement | Measurement     | same step |
// | command     | out | command     | ActuatorCommand | every step: u_m |
//
//   e = y_d - y
//   D_k = (T_f D_{k-1} + k_d (e_k - e_{k-1})) / (T_f + T)      filtered derivative (backward Euler)
//   v   = k_p e + I + D + k_ff y_d_ddot
//   u_m = sat(v, +-u_max)  (u_max = 0: no limit)
//   I_{k+1} = I_k + T (k_i e_k + (u_m - v) / T_t)              back-calculation anti-windup
// The derivative term starts at 0 (no kick from the initial error).
//
// missed_inputs: predict (default) - a step without a new reference carries
// it along its derivatives (runtime/missed_inputs.h), as the paper's
// controller and the ADRC baseline do; reuse: the old sample as it is. A
// missed measurement is reused either way: the PID has no estimate to move it
// along with (docs/faults.md, "Missed samples"). The same bits whenever every
// sample arrives.

#include <string>

#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/missed_inputs.h"
#include "runtime/registry.h"

namespace sbw {

class PidController final : public Component {
 public:
  struct Params {
    double kp = 940.0;                                    // [N m / rad]
    double ki = 4000.0;                                   // [N m / (rad s)]
    double kd = 30.0;                                     // [N m s / rad]
    double derivative_filter = 0.002;                     // T_f [s]
    double torque_limit = 0.0;                            // u_max [N m]; 0 = none
    double tracking_time = 0.05;                          // T_t [s], anti-windup back-calculation
    double feedforward = 0.0;                             // k_ff [N m s^2 / rad] on y_d_ddot
    MissedInputs missed_inputs = MissedInputs::kPredict;  // predict | reuse: a reference without a new sample this step

    template <class V>
    void visit(V& v) {
      v("kp", kp, non_negative());
      v("ki", ki, non_negative());
      v("kd", kd, non_negative());
      v("derivative_filter", derivative_filter, positive());
      v("torque_limit", torque_limit, non_negative());
      v("tracking_time", tracking_time, positive());
      v("feedforward", feedforward);
      v("missed_inputs", missed_inputs);
    }
  };

  PidController(std::string name, const Params& params, const BuildContext& ctx);
  StepStatus step(const StepContext& ctx) override;
  void reset() override;

 private:
  Params params_;
  bool first_ = true;
  double previous_error_ = 0, derivative_ = 0, integral_ = 0;
  MissedReference missed_reference_;  // missed_inputs
  InputPort<msg::Reference>& reference_ = declare_input<msg::Reference>("reference", Delay::kSameStep);
  InputPort<msg::Measurement>& measurement_ = declare_input<msg::Measurement>("measurement", Delay::kSameStep);
  OutputPort<msg::ActuatorCommand>& out_ = declare_output<msg::ActuatorCommand>("command");
};

}  // namespace sbw
