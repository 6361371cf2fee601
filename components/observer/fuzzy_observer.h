#pragma once
// observer: the fuzzy state observer (eq. 20), n = 4 states as printed, or
// n = 2 states [delta_f, delta_f_dot] on the plant's true relative-degree-2
// structure (docs/deviations.md).
//
// Ports
// | port        | dir | topic       | type            | timing |
// |-------------|-----|-------------|-----------------|--------|
// | measurement | in  | measurement | Measurement     | same step: y(k) |
// | actuation   | in  | actuation   | Actuation       | delayed: applied u(k-1); initial 0 (torque_input: applied) |
// | command     | in  | command     | ActuatorCommand | delayed: commanded u_m(k-1); initial 0 (torque_input:
// commanded) | | weights     | in  | weights     | FuzzyWeights    | delayed: W_hat(k-1); initial 0; optional (0
// without a producer) | | estimate    | out | estimate    | StateEstimate   | every step: x_hat(k) |
//
// Equations (eq. 20), e_1 = y - x_hat_1:
//   x_hat_i' = x_hat_{i+1} + W_hat_i^T Phi(x_hat) + k_i e_1,   i = 1..n-1
//   x_hat_n' = h_bar u + W_hat_n^T Phi(x_hat) + k_n e_1
// u is the applied torque (torque_input: applied, the paper's eq. 20/51: the
// fault is in effect measured) or the commanded one, u_m (torque_input:
// commanded: the observer does not know the actuator fault; docs/faults.md).
// W_hat_i is row i of the controller's weights (the controller owns the
// adaptive laws; the weights reach the observer over a delayed edge).
// x_hat(0) is configured; x_hat(k) integrates over [t_{k-1}, t_k] with
// y(k), u(k-1) and W_hat(k-1) held, by `substeps` RK4 steps.
//
// missed_inputs: predict (default) - a step without a new measurement (lost,
// late, or from a slower sensor: runtime/missed_inputs.h) uses the prediction
// y = x_hat_1 + e_1 of the last step that had one, i.e. the old measurement
// moved along with the estimate, instead of the old y as if it were current:
// with k_2 = 3600 a y a few periods old drives x_hat_2 away
// (docs/faults.md, "Missed samples"). reuse: the old y as it is. Identical
// whenever every measurement arrives.

#include <array>
#include <string>
#include <vector>

#include "control_math/fuzzy_basis.h"
#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/missed_inputs.h"
#include "runtime/registry.h"

namespace sbw {

class FuzzyObserverComponent final : public Component {
 public:
  static constexpr std::size_t kMaxStates = 4;
  using Vec = std::array<double, kMaxStates>;

  struct Params {
    int64_t states = 2;
    std::vector<double> gains = {120.0, 3600.0};  // K = [k_1 .. k_n]
    std::vector<double> initial_estimate;         // x_hat(0); default zeros
    double h_bar = 20.0 / 5.6;                    // known control gain mu/J_eq (Table 1)
    int64_t substeps = 1;
    enum class TorqueInput { kApplied, kCommanded } torque_input = TorqueInput::kApplied;  // u (eq. 20) | u_m
    MissedInputs missed_inputs = MissedInputs::kPredict;  // predict | reuse: a step without a new measurement

    template <class V>
    void visit(V& v) {
      v("states", states);
      v("gains", gains);
      v("initial_estimate", initial_estimate);
      v("h_bar", h_bar, positive());
      v("substeps", substeps, int_between(1, 10000));
      v("torque_input", torque_input);
      v("missed_inputs", missed_inputs);
    }
    void validate(const ConfigLocation& where) const;
  };

  FuzzyObserverComponent(std::string name, const Params& params, const BuildContext& ctx);
  StepStatus step(const StepContext& ctx) override;
  void reset() override;

  // dx_hat/dt of eq. (20) for n states (exposed for tests).
  static Vec derivative(const Vec& x_hat, std::size_t n, const Vec& gains, double h_bar, double y, double u,
                        const std::array<double, 20>& w_hat);

 private:
  Params params_;
  std::size_t n_;
  Vec gains_{};
  Vec x_hat_{};
  MissedMeasurement missed_measurement_;  // missed_inputs
  InputPort<msg::Measurement>& measurement_ = declare_input<msg::Measurement>("measurement", Delay::kSameStep);
  // One of the two, by torque_input.
  InputPort<msg::Actuation>* actuation_ = nullptr;
  InputPort<msg::ActuatorCommand>* command_ = nullptr;
  // Optional: a controller without fuzzy weights (PID, ADRC) leaves them 0.
  InputPort<msg::FuzzyWeights>& weights_ = declare_input<msg::FuzzyWeights>(
      "weights", Delay::kDelayed, msg::FuzzyWeights{}, WhenStale::kKeepLast, Wiring::kOptional);
  OutputPort<msg::StateEstimate>& out_ = declare_output<msg::StateEstimate>("estimate");
};

template <>
struct EnumNames<FuzzyObserverComponent::Params::TorqueInput> {
  using T = FuzzyObserverComponent::Params::TorqueInput;
  static constexpr std::pair<T, const char*> values[] = {{T::kApplied, "applied"}, {T::kCommanded, "commanded"}};
};

}  // namespace sbw
