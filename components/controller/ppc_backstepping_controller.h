#pragma once
// controller: finite-time prescribed-performance adaptive fuzzy fault-tolerant
// control with dynamic surface filters (eq. 12-17, 25-59).
//
// Ports
// | port        | dir | topic       | type            | timing |
// |-------------|-----|-------------|-----------------|--------|
// | reference   | in  | reference   | Reference       | same step: y_d, y_d', mu, mu' |
// | measurement | in  | measurement | Measurement     | same step: y(k) |
// | estimate    | in  | estimate    | StateEstimate   | same step: x_hat(k) |
// | command     | out | command     | ActuatorCommand | every step: u_m(k) |
// | diagnostics | out | diagnostics | ControllerDiagnostics | every step: z_i, alpha_i, omega_i, omega_i', psi,
// varpi_hat, r_hat | | weights     | out | weights     | FuzzyWeights    | every step: W_hat(k), for the observer (eq.
// 20) |
//
// Common to both designs (p = 0.95, sig(z) = sign(z)|z|^(2p-1)):
//   chi_1 = y - y_d;  z_1, psi from the PPC transform (eq. 13-17);  e_1 = y - x_hat_1
//   DSC filters (eq. 26): kappa_i omega_i' + omega_i = alpha_{i-1}, omega_i(0) = alpha_{i-1}(0)
//   z_i = x_hat_i - omega_i (eq. 25)
//   W_hat_1' = gamma_1 psi z_1 Phi_1 - sigma_1 W_hat_1 (34);  W_hat_i' = gamma_i z_i Phi_i - sigma_i W_hat_i (43, 49,
//   55) varpi_hat' = gamma_varpi h z_n alpha_n - sigma_varpi varpi_hat (58);  r_hat' = gamma_r h z_n - sigma_r r_hat
//   (59)
//
// design: published (n = 4, as printed, typos corrected per docs/deviations.md)
//   alpha_1 = -c_1 sig(z_1)/psi - W_hat_1^T Phi_1(x_hat_1) - k_psi psi z_1 + y_d' + chi_1 mu'/mu      (33)
//   alpha_2 = -c_2 sig(z_2) - k_2 e_1 - (5+tau)/2 z_2 - W_hat_2^T Phi_2(x_hat_1..2) + omega_2'       (42)
//   alpha_3 = -c_3 sig(z_3) - k_3 e_1 - (5+tau)/2 z_3 - W_hat_3^T Phi_3(x_hat_1..3) + omega_3'       (48)
//   alpha_4 =  c_4 sig(z_4) + k_4 e_1 + z_4 + W_hat_4^T Phi_4(x_hat) - omega_4' + h r_hat            (54)
//   u_m = -varpi_hat alpha_4                                                                        (57)
//   with k_psi = (4+tau)/2 as printed.
//
// design: relative_degree_2 (n = 2: x_1 = delta_f, x_2 = delta_f_dot; the working variant)
//   alpha_1 = -c_1 sig(z_1)/psi - k_psi psi z_1 + y_d' + chi_1 mu'/mu          (33 without W_1: f_1 = 0)
//   alpha_2 =  c_2 sig(z_2) + k_2 e_1 + z_2 + W_hat_2^T Phi_2(x_hat) - omega_2' + h r_hat    (54 on n = 2)
//   u_m = -varpi_hat alpha_2 / h   (alpha_2 is an acceleration; u_m a torque)
//   varpi_hat is projected onto [varpi_min, inf) (varpi* = 1/eta_bar >= 1).
//
// virtual_control_derivative (relative_degree_2 only for exact; Table 2):
//   dsc    omega_2 filters alpha_1 (eq. 26); alpha_2 uses omega_2' = (alpha_1 - omega_2)/kappa_2
//   exact  no filter: z_2 = x_hat_2 - alpha_1 and alpha_2 uses d alpha_1/dt, computed by
//          forward-mode AD along the observer's dynamics (first_virtual_control.h);
//          kappa is unused. The published n = 4 design would need up to the third
//          derivative of W_hat-dependent virtual controls and is not offered exact.
//
// missed_inputs: predict (default) - an input without a new sample this step
// (lost, late, from a slower producer: runtime/missed_inputs.h) is predicted,
// not used as if current: the measurement as y = x_hat_1 + e_1 of the last
// step that had one (the old y moved along with the estimate), the reference
// along the derivatives it carries over its age dt:
//   y_d + y_d' dt + y_d'' dt^2/2, y_d' + y_d'' dt (and mu alike).
// reuse: the old samples as they are. Identical whenever every sample
// arrives; measured in docs/faults.md, "Missed samples".
//
// fault_compensation: false freezes varpi_hat = varpi_hat_0 and r_hat = 0
// (the paper's "fuzzy control without fault-tolerant technology").
// Controller states advance by one period after each step: filters exactly
// (ZOH of alpha), adaptive parameters by forward Euler.

#include <array>
#include <string>
#include <vector>

#include "control_math/fuzzy_basis.h"
#include "control_math/ppc.h"
#include "controller/first_virtual_control.h"
#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/missed_inputs.h"
#include "runtime/registry.h"

namespace sbw {

class PpcBacksteppingController final : public Component {
 public:
  static constexpr std::size_t kMaxOrder = 4;
  static constexpr std::size_t kRules = control::kFuzzyRules;

  struct Params {
    enum class Design { kPublished, kRelativeDegree2 } design = Design::kRelativeDegree2;
    bool fault_compensation = true;
    enum class Derivative { kDsc, kExact } virtual_control_derivative = Derivative::kDsc;
    double h_bar = 20.0 / 5.6;                             // known control gain (Table 1)
    std::vector<double> observer_gains = {120.0, 3600.0};  // k_i: must equal the observer's gains
    std::vector<double> c = {10.0, 20.0};                  // c_i
    std::vector<double> kappa = {0.02};                    // kappa_2..kappa_n
    double p = 0.95;
    double tau = 1.0;
    double k_psi = 0.05;                     // weight of the psi z_1 term of (33); (4+tau)/2 as printed
    std::vector<double> gamma = {1.0, 1.0};  // gamma_i
    std::vector<double> sigma = {1.0, 1.0};  // sigma_i
    double gamma_varpi = 0.01;
    double sigma_varpi = 0.0;
    double gamma_r = 1.0;
    double sigma_r = 0.1;
    double varpi_hat_0 = 1.0;
    double r_hat_0 = 0.0;
    double varpi_min = 1.0;  // projection bound (relative_degree_2 only)
    double rho_min = 1.0;
    double rho_max = 1.0;
    MissedInputs missed_inputs = MissedInputs::kPredict;  // predict | reuse: inputs without a new sample this step

    template <class V>
    void visit(V& v) {
      v("design", design);
      v("fault_compensation", fault_compensation);
      v("virtual_control_derivative", virtual_control_derivative);
      v("h_bar", h_bar, positive());
      v("observer_gains", observer_gains, all_positive());
      v("c", c, all_positive());
      v("kappa", kappa, all_positive());
      v("p", p, open_between(0.5, 1.0));
      v("tau", tau, positive());
      v("k_psi", k_psi, non_negative());
      v("gamma", gamma, all_positive());
      v("sigma", sigma, all_positive());
      v("gamma_varpi", gamma_varpi, non_negative());
      v("sigma_varpi", sigma_varpi, non_negative());
      v("gamma_r", gamma_r, non_negative());
      v("sigma_r", sigma_r, non_negative());
      v("varpi_hat_0", varpi_hat_0, positive());
      v("r_hat_0", r_hat_0);
      v("varpi_min", varpi_min, non_negative());
      v("rho_min", rho_min, positive());
      v("rho_max", rho_max, positive());
      v("missed_inputs", missed_inputs);
    }
    void validate(const ConfigLocation& where) const;
    std::size_t order() const { return design == Design::kPublished ? 4 : 2; }
  };

  PpcBacksteppingController(std::string name, const Params& params, const BuildContext& ctx);
  StepStatus step(const StepContext& ctx) override;
  void reset() override;

 private:
  using Vec = std::array<double, kMaxOrder>;
  using Basis = std::array<control::FuzzyBasis, kMaxOrder>;
  // One step's signals: error surfaces, virtual controls, DSC filter rates, basis functions.
  struct Surfaces {
    Vec z{}, alpha{}, omega_dot{};
    Basis phi{};
  };

  // Step 1 (eq. 13-17, 33): the PPC transform and alpha_1, from the measurement or the estimate's rate.
  FirstVirtualControl first_step(double y, const std::array<double, 4>& x_hat, const msg::Reference& ref) const;
  // Steps 2..n (eq. 42, 48, 54): error surfaces against the DSC filter (or alpha_{i-1} itself), virtual controls.
  void later_steps(const std::array<double, 4>& x_hat, double e1, const FirstVirtualControl& first, Surfaces& s);
  void publish(const Surfaces& s, double u_m, const FirstVirtualControl& first);
  // The state for the next step: DSC filters (eq. 26), weights (eq. 34, 43, 49, 55), fault estimates (eq. 58-59).
  void adapt(const Surfaces& s, const FirstVirtualControl& first, double period);

  Params params_;
  bool published_;
  bool exact_derivative_;  // virtual_control_derivative: exact
  std::size_t n_;
  control::PpcTransform ppc_;
  double exponent_;  // 2p - 1
  FirstStepGains first_step_gains_;

  // Controller state (advanced after each step).
  bool first_step_ = true;
  MissedMeasurement missed_measurement_;  // missed_inputs
  MissedReference missed_reference_;
  Vec omega_{};                                     // omega_i in omega_[i-1], i = 2..n
  std::array<double, kMaxOrder * kRules> w_hat_{};  // row i-1: W_hat_i
  double varpi_hat_ = 0;
  double r_hat_ = 0;

  InputPort<msg::Reference>& reference_ = declare_input<msg::Reference>("reference", Delay::kSameStep);
  InputPort<msg::Measurement>& measurement_ = declare_input<msg::Measurement>("measurement", Delay::kSameStep);
  InputPort<msg::StateEstimate>& estimate_ = declare_input<msg::StateEstimate>("estimate", Delay::kSameStep);
  OutputPort<msg::ActuatorCommand>& command_ = declare_output<msg::ActuatorCommand>("command");
  OutputPort<msg::ControllerDiagnostics>& diagnostics_ = declare_output<msg::ControllerDiagnostics>("diagnostics");
  OutputPort<msg::FuzzyWeights>& weights_ = declare_output<msg::FuzzyWeights>("weights");
};

template <>
struct EnumNames<PpcBacksteppingController::Params::Design> {
  using D = PpcBacksteppingController::Params::Design;
  static constexpr std::pair<D, const char*> values[] = {{D::kPublished, "published"},
                                                         {D::kRelativeDegree2, "relative_degree_2"}};
};
template <>
struct EnumNames<PpcBacksteppingController::Params::Derivative> {
  using D = PpcBacksteppingController::Params::Derivative;
  static constexpr std::pair<D, const char*> values[] = {{D::kDsc, "dsc"}, {D::kExact, "exact"}};
};

}  // namespace sbw
