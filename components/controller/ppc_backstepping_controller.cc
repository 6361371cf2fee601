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
      throw_config_error(where, fmt::format("{} must have {} entries for design '{}', got {}", key, size, design,
                                            v.size()));
  };
  expect("observer_gains", observer_gains, n);
  expect("c", c, n);
  expect("kappa", kappa, n - 1);
  expect("gamma", gamma, n);
  expect("sigma", sigma, n);
}

PpcBacksteppingController::PpcBacksteppingController(std::string name, const Params& params, const BuildContext&)
    : Component(std::move(name)),
      params_(params),
      published_(params.design == "published"),
      n_(params.order()),
      ppc_(params.rho_min, params.rho_max),
      exponent_(2.0 * params.p - 1.0),
      varpi_hat_(params.varpi_hat_0),
      r_hat_(params.fault_compensation ? params.r_hat_0 : 0.0) {
  declare(reference_, "reference");
  declare(measurement_, "measurement");
  declare(estimate_, "estimate");
  declare(out_, "command");
}

StepStatus PpcBacksteppingController::step(const StepContext& ctx) {
  const msg::Reference& ref = reference_.get();
  const double y = measurement_.get().y();
  const auto& x_hat = estimate_.get().x_hat();
  const Params& P = params_;
  const double h = P.h_bar;
  const std::size_t n = n_;

  // Tracking error and PPC transform (eq. 13-17).
  const double chi_1 = y - ref.y_d();
  const control::PpcResult ppc = ppc_.evaluate(chi_1, ref.mu());
  const double z1 = ppc.z1;
  const double psi = ppc.psi;
  const double e1 = y - x_hat[0];

  Vec z{}, alpha{}, omega_dot{};
  std::array<control::FuzzyBasis, kMaxOrder> phi{};
  z[0] = z1;

  // Step 1: alpha_1 (eq. 33).
  alpha[0] = -P.c[0] * sig_pow(z1, exponent_) / psi - P.k_psi * psi * z1 + ref.y_d_dot() +
             chi_1 * ref.mu_dot() / ref.mu();
  if (published_) {
    phi[0] = fuzzy_basis(x_hat.data(), 1);
    alpha[0] -= fuzzy_output(&w_hat_[0], phi[0]);
  }

  // Steps 2..n: DSC filter, error surface, virtual control.
  for (std::size_t i = 1; i < n; ++i) {
    if (first_step_) omega_[i] = alpha[i - 1];  // eq. (26): omega_i(0) = alpha_{i-1}(0)
    omega_dot[i] = (alpha[i - 1] - omega_[i]) / P.kappa[i - 1];
    z[i] = x_hat[i] - omega_[i];
    const bool last = (i + 1 == n);
    // Phi_i(x_hat_1..i) in the controller; the last step uses the full estimate.
    phi[i] = fuzzy_basis(x_hat.data(), published_ ? (last ? n : i + 1) : n);
    const double w_phi = fuzzy_output(&w_hat_[i * kRules], phi[i]);
    const double k_i = P.observer_gains[i];
    if (!last) {  // eq. (42), (48); (48) ends with + omega_3' (printed + omega_3)
      alpha[i] = -P.c[i] * sig_pow(z[i], exponent_) - k_i * e1 - (5.0 + P.tau) / 2.0 * z[i] - w_phi + omega_dot[i];
    } else {      // eq. (54) with + h r_hat (printed - h r_hat)
      alpha[i] = P.c[i] * sig_pow(z[i], exponent_) + k_i * e1 + z[i] + w_phi - omega_dot[i] + h * r_hat_;
    }
  }

  // Control law (eq. 57).
  const double alpha_n = alpha[n - 1];
  const double u_m = published_ ? -varpi_hat_ * alpha_n : -varpi_hat_ * alpha_n / h;

  msg::ActuatorCommand& out = out_.sample();
  out.u_m(u_m);
  out.z(z);
  out.alpha(alpha);
  Vec omega_out{};
  for (std::size_t i = 1; i < n; ++i) omega_out[i] = omega_[i];
  out.omega(omega_out);
  out.psi(psi);
  out.w_hat(w_hat_);
  out.varpi_hat(varpi_hat_);
  out.r_hat(r_hat_);
  out.funnel_violation(!ppc.inside);

  // Advance the controller state to the next step.
  const double T = ctx.period;
  for (std::size_t i = 1; i < n; ++i) omega_[i] += (1.0 - std::exp(-T / P.kappa[i - 1])) * (alpha[i - 1] - omega_[i]);
  for (std::size_t i = 0; i < n; ++i) {
    if (i == 0 && !published_) continue;  // f_1 = 0 on the true structure: no W_hat_1
    const double drive = (i == 0) ? psi * z1 : z[i];  // eq. (34) vs (43, 49, 55)
    double* w = &w_hat_[i * kRules];
    for (std::size_t q = 0; q < kRules; ++q) w[q] += T * (P.gamma[i] * drive * phi[i][q] - P.sigma[i] * w[q]);
  }
  if (P.fault_compensation) {
    const double zn = z[n - 1];
    varpi_hat_ += T * (P.gamma_varpi * h * zn * alpha_n - P.sigma_varpi * varpi_hat_);  // eq. (58)
    if (!published_) varpi_hat_ = std::max(varpi_hat_, P.varpi_min);
    r_hat_ += T * (P.gamma_r * h * zn - P.sigma_r * r_hat_);  // eq. (59)
  }
  first_step_ = false;
  return StepStatus::ok();
}

}  // namespace sbw
