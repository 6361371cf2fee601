#include "observer/fuzzy_observer.h"

#include <fmt/format.h>

namespace sbw {

void FuzzyObserverComponent::Params::validate(const ConfigLocation& where) const {
  if (states != 2 && states != 4) throw_config_error(where, fmt::format("states must be 2 or 4, got {}", states));
  if (gains.size() != static_cast<std::size_t>(states))
    throw_config_error(where, fmt::format("gains must have {} entries (one per state), got {}", states, gains.size()));
  for (double k : gains)
    if (!(k > 0)) throw_config_error(where, fmt::format("gains must all be > 0, got {}", k));
  if (!initial_estimate.empty() && initial_estimate.size() != static_cast<std::size_t>(states))
    throw_config_error(where,
                       fmt::format("initial_estimate must have {} entries, got {}", states, initial_estimate.size()));
}

FuzzyObserverComponent::FuzzyObserverComponent(std::string name, const Params& params, const BuildContext&)
    : Component(std::move(name)),
      params_(params),
      n_(static_cast<std::size_t>(params.states)),
      missed_measurement_(params.missed_inputs == MissedInputs::kPredict) {
  for (std::size_t i = 0; i < n_; ++i) gains_[i] = params.gains[i];
  if (params.torque_input == Params::TorqueInput::kApplied)
    actuation_ = &declare_input<msg::Actuation>("actuation", Delay::kDelayed);
  else
    command_ = &declare_input<msg::ActuatorCommand>("command", Delay::kDelayed);
  reset();
}

void FuzzyObserverComponent::reset() {
  missed_measurement_.reset();
  x_hat_ = Vec{};
  for (std::size_t i = 0; i < n_; ++i)
    if (!params_.initial_estimate.empty()) x_hat_[i] = params_.initial_estimate[i];
}

FuzzyObserverComponent::Vec FuzzyObserverComponent::derivative(const Vec& x_hat, std::size_t n, const Vec& gains,
                                                               double h_bar, double y, double u,
                                                               const std::array<double, 20>& w_hat) {
  const control::FuzzyBasis phi = control::fuzzy_basis(x_hat.data(), n);
  const double e1 = y - x_hat[0];
  Vec dx{};
  for (std::size_t i = 0; i < n; ++i) {
    const double drive = (i + 1 < n) ? x_hat[i + 1] : h_bar * u;
    dx[i] = drive + control::fuzzy_output(&w_hat[i * control::kFuzzyRules], phi) + gains[i] * e1;
  }
  return dx;
}

StepStatus FuzzyObserverComponent::step(const StepContext& ctx) {
  const double y = missed_measurement_.y(measurement_.get(), x_hat_[0]);
  if (ctx.step > 0) {
    const double u = actuation_ != nullptr ? actuation_->get().u() : command_->get().u_m();
    const auto& w = weights_.get().w_hat();
    const double h = ctx.period / static_cast<double>(params_.substeps);
    auto f = [&](const Vec& x) { return derivative(x, n_, gains_, params_.h_bar, y, u, w); };
    auto axpy = [this](const Vec& x, double a, const Vec& k) {
      Vec r = x;
      for (std::size_t i = 0; i < n_; ++i) r[i] += a * k[i];
      return r;
    };
    for (int64_t s = 0; s < params_.substeps; ++s) {
      const Vec k1 = f(x_hat_);
      const Vec k2 = f(axpy(x_hat_, 0.5 * h, k1));
      const Vec k3 = f(axpy(x_hat_, 0.5 * h, k2));
      const Vec k4 = f(axpy(x_hat_, h, k3));
      for (std::size_t i = 0; i < n_; ++i) x_hat_[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
  }
  msg::StateEstimate& e = out_.sample();
  e.n_states(static_cast<uint8_t>(n_));
  e.x_hat(x_hat_);
  e.e_1(y - x_hat_[0]);
  missed_measurement_.remember_innovation(y - x_hat_[0]);
  return StepStatus::ok();
}

}  // namespace sbw
