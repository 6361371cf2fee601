#include "controller/ppc_backstepping_controller.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace sbw {

using control::fuzzy_basis;
using control::fuzzy_output;
using control::sig_pow;

void PpcBacksteppingController::Params::validate(const ConfigLocation& where) const {
  const std::size_t n = order();
  auto expect = [&](const char* key, const std::vector<double>& v, std::size_t size) {
    if (v.size() != size)
      throw_config_error(
          where, fmt::format("{} must have {} entries for design '{}', got {}", key, size, name_of(design), v.size()));
  };
  expect("observer_gains", observer_gains, n);
  expect("c", c, n);
  expect("kappa", kappa, n - 1);
  expect("gamma", gamma, n);
  expect("sigma", sigma, n);
  if (virtual_control_derivative == Derivative::kExact && design != Design::kRelativeDegree2)
    throw_config_error(where, "virtual_control_derivative: exact is implemented for design 'relative_degree_2' only");
}

PpcBacksteppingController::PpcBacksteppingController(std::string name, const Params& params, const BuildContext&)
    : Component(std::move(name)),
      params_(params),
      published_(params.design == Params::Design::kPublished),
      exact_derivative_(params.virtual_control_derivative == Params::Derivative::kExact),
      n_(params.order()),
      ppc_(params.rho_min, params.rho_max),
      exponent_(2.0 * params.p - 1.0),
      first_step_gains_{params.c[0], params.k_psi, 2.0 * params.p - 1.0},
      missed_measurement_(params.missed_inputs == MissedInputs::kPredict),
      missed_reference_(params.missed_inputs == MissedInputs::kPredict) {
  reset();
}

void PpcBacksteppingController::reset() {
  missed_measurement_.reset();
  missed_reference_.reset();
  first_step_ = true;
  omega_ = Vec{};
  w_hat_.fill(0.0);
  varpi_hat_ = params_.varpi_hat_0;
  r_hat_ = params_.fault_compensation ? params_.r_hat_0 : 0.0;
}

FirstVirtualControl PpcBacksteppingController::first_step(double y, const std::array<double, 4>& x_hat,
                                                          const msg::Reference& ref) const {
  const FirstStepSignals signals{y, ref.y_d(), ref.y_d_dot(), ref.mu(), ref.mu_dot()};
  if (!exact_derivative_) return first_virtual_control(ppc_, first_step_gains_, signals);
  // y' along the observer (eq. 20, f_1 = 0): x_hat_1' = x_hat_2 + k_1 e_1.
  const double e1 = y - x_hat[0];
  const FirstStepRates rates{x_hat[1] + params_.observer_gains[0] * e1, ref.y_d_dot(), ref.y_d_ddot(), ref.mu_dot(),
                             ref.mu_ddot()};
  return first_virtual_control_with_rate(ppc_, first_step_gains_, signals, rates);
}

void PpcBacksteppingController::later_steps(const std::array<double, 4>& x_hat, double e1,
                                            const FirstVirtualControl& first, Surfaces& s) {
  const Params& P = params_;
  const std::size_t n = n_;
  for (std::size_t i = 1; i < n; ++i) {
    if (exact_derivative_) {  // n = 2: i = 1 only
      omega_[i] = s.alpha[i - 1];
      s.omega_dot[i] = first.alpha_1_dot;
    } else {
      if (first_step_) omega_[i] = s.alpha[i - 1];  // eq. (26): omega_i(0) = alpha_{i-1}(0)
      s.omega_dot[i] = (s.alpha[i - 1] - omega_[i]) / P.kappa[i - 1];
    }
    s.z[i] = x_hat[i] - omega_[i];
    const bool last = (i + 1 == n);
    // Phi_i(x_hat_1..i) in the controller; the last step uses the full estimate.
    s.phi[i] = fuzzy_basis(x_hat.data(), published_ ? (last ? n : i + 1) : n);
    const double w_phi = fuzzy_output(&w_hat_[i * kRules], s.phi[i]);
    const double k_i = P.observer_gains[i];
    if (!last) {  // eq. (42), (48); (48) ends with + omega_3' (printed + omega_3)
      s.alpha[i] =
          -P.c[i] * sig_pow(s.z[i], exponent_) - k_i * e1 - (5.0 + P.tau) / 2.0 * s.z[i] - w_phi + s.omega_dot[i];
    } else {  // eq. (54) with + h r_hat (printed - h r_hat)
      s.alpha[i] = P.c[i] * sig_pow(s.z[i], exponent_) + k_i * e1 + s.z[i] + w_phi - s.omega_dot[i] + P.h_bar * r_hat_;
    }
  }
}

void PpcBacksteppingController::publish(const Surfaces& s, double u_m, const FirstVirtualControl& first) {
  command_.sample().u_m(u_m);
  msg::ControllerDiagnostics& d = diagnostics_.sample();
  d.z(s.z);
  d.alpha(s.alpha);
  Vec omega_out{};
  for (std::size_t i = 1; i < n_; ++i) omega_out[i] = omega_[i];
  d.omega(omega_out);
  d.omega_dot(s.omega_dot);
  d.psi(first.psi);
  d.varpi_hat(varpi_hat_);
  d.r_hat(r_hat_);
  d.funnel_violation(!first.inside);
  weights_.sample().w_hat(w_hat_);
}

void PpcBacksteppingController::adapt(const Surfaces& s, const FirstVirtualControl& first, double period) {
  const Params& P = params_;
  const std::size_t n = n_;
  const double T = period;
  if (!exact_derivative_)
    for (std::size_t i = 1; i < n; ++i)
      omega_[i] += (1.0 - std::exp(-T / P.kappa[i - 1])) * (s.alpha[i - 1] - omega_[i]);
  for (std::size_t i = 0; i < n; ++i) {
    if (i == 0 && !published_) continue;                             // f_1 = 0 on the true structure: no W_hat_1
    const double drive = (i == 0) ? first.psi * first.z_1 : s.z[i];  // eq. (34) vs (43, 49, 55)
    double* w = &w_hat_[i * kRules];
    for (std::size_t q = 0; q < kRules; ++q) w[q] += T * (P.gamma[i] * drive * s.phi[i][q] - P.sigma[i] * w[q]);
  }
  if (P.fault_compensation) {
    const double zn = s.z[n - 1];
    const double alpha_n = s.alpha[n - 1];
    varpi_hat_ += T * (P.gamma_varpi * P.h_bar * zn * alpha_n - P.sigma_varpi * varpi_hat_);  // eq. (58)
    if (!published_) varpi_hat_ = std::max(varpi_hat_, P.varpi_min);
    r_hat_ += T * (P.gamma_r * P.h_bar * zn - P.sigma_r * r_hat_);  // eq. (59)
  }
}

StepStatus PpcBacksteppingController::step(const StepContext& ctx) {
  const auto& x_hat = estimate_.get().x_hat();
  const double y = missed_measurement_.y(measurement_.get(), x_hat[0]);
  missed_measurement_.remember_innovation(y - x_hat[0]);
  const msg::Reference& ref = missed_reference_.at(reference_.get(), ctx);

  // Tracking error, PPC transform (eq. 13-17) and alpha_1 (eq. 33).
  const double e1 = y - x_hat[0];
  const FirstVirtualControl first = first_step(y, x_hat, ref);
  Surfaces s;
  s.z[0] = first.z_1;
  s.alpha[0] = first.alpha_1;
  if (published_) {
    s.phi[0] = fuzzy_basis(x_hat.data(), 1);
    s.alpha[0] -= fuzzy_output(&w_hat_[0], s.phi[0]);
  }
  later_steps(x_hat, e1, first, s);

  // Control law (eq. 57).
  const double alpha_n = s.alpha[n_ - 1];
  const double u_m = published_ ? -varpi_hat_ * alpha_n : -varpi_hat_ * alpha_n / params_.h_bar;
  publish(s, u_m, first);
  adapt(s, first, ctx.period);
  first_step_ = false;
  return StepStatus::ok();
}

}  // namespace sbw
