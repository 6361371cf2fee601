#include "plant/plant.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <type_traits>

namespace sbw {
namespace {
const char* const kStateNames[4] = {"delta_f", "beta", "yaw_rate", "delta_f_dot"};

plant::State axpy(const plant::State& x, double a, const plant::State& k) {
  return {x[0] + a * k[0], x[1] + a * k[1], x[2] + a * k[2], x[3] + a * k[3]};
}
}  // namespace

void PlantComponent::Params::validate(const ConfigLocation& where) const {
  if (initial_state.size() != 4)
    throw_config_error(where, fmt::format("initial_state must have 4 entries [delta_f, beta, yaw_rate, delta_f_dot], "
                                          "got {}",
                                          initial_state.size()));
}

// Sets one vehicle parameter by its key (a ParamChange names it).
struct VehicleParamChanger {
  const ParamChange& change;
  double level;
  bool found = false;
  template <class T>
  void operator()(const char* key, T& value, Check<T> = {}) {
    if constexpr (std::is_same_v<T, double>) {
      if (change.param != key) return;
      found = true;
      const double faulty = change.op == ParamChange::Op::kScale ? value * change.value : change.value;
      value = level >= 1.0 ? faulty : value + level * (faulty - value);
    }
  }
};

PlantComponent::PlantComponent(std::string name, const Params& params, const BuildContext& ctx)
    : Component(std::move(name)),
      params_(params),
      faults_(ctx.faults),
      vehicle_(params.vehicle),
      coefficients_(params.vehicle) {
  if (faults_)
    for (const FaultInstance* f : faults_->on(FaultCategory::kEnvironment, ctx.name)) {
      faults_->claim(*f);
      Environment e{f, f->kind->environment(*f->spec->params)->changes()};
      for (const ParamChange& c : e.changes) {  // a kind that names a parameter the plant does not have
        plant::VehicleParams probe;
        VehicleParamChanger changer{c, 1.0};
        probe.visit(changer);
        if (!changer.found)
          throw_config_error(f->spec->where, fmt::format("the plant has no vehicle parameter '{}'", c.param));
      }
      environment_.push_back(std::move(e));
    }
  const double half_substep = static_cast<double>(ctx.period_ns * ctx.every) * 1e-9 / static_cast<double>(params.substeps) / 2.0;
  rot_sin_ = std::sin(params.disturbance_frequency * half_substep);
  rot_cos_ = std::cos(params.disturbance_frequency * half_substep);
  reset();
}

void PlantComponent::reset() {
  std::copy(params_.initial_state.begin(), params_.initial_state.end(), x_.begin());
  applied_torque_ = 0;
  vehicle_ = params_.vehicle;
  coefficients_ = plant::Coefficients(vehicle_);
}

plant::VehicleParams PlantComponent::vehicle_at(int64_t k) const {
  plant::VehicleParams v = params_.vehicle;
  for (const Environment& e : environment_) {
    const double level = e.fault->schedule.level(k);
    if (level == 0) continue;
    for (const ParamChange& c : e.changes) {
      VehicleParamChanger changer{c, level};
      v.visit(changer);
    }
  }
  return v;
}

double PlantComponent::disturbance(double t) const {
  return params_.disturbance_amplitude * std::sin(params_.disturbance_frequency * t);
}

StepStatus PlantComponent::step(const StepContext& ctx) {
  if (ctx.step > 0) {
    if (!environment_.empty()) {  // the parameters over [t_{k-1}, t_k]: those of step k-1
      const plant::VehicleParams v = vehicle_at(ctx.step - 1);
      if (!plant::same_parameters(v, vehicle_)) {
        vehicle_ = v;
        coefficients_ = plant::Coefficients(vehicle_);
      }
    }
    double u = actuation_.get().u();
    if (params_.torque_limit > 0) u = std::clamp(u, -params_.torque_limit, params_.torque_limit);
    applied_torque_ = u;
    const int64_t n = params_.substeps;
    const double h = ctx.period / static_cast<double>(n);
    const double t0 = ctx.time - ctx.period;
    // d(t) = A sin(w t) at the 2n+1 RK4 stage times t0 + j h/2, by rotating
    // (sin, cos)(w t0) by w h/2: one sin/cos pair per period instead of 2n
    // sin calls; exact to a few ulp, and the same bits on every run.
    const double A = params_.disturbance_amplitude;
    double sn = std::sin(params_.disturbance_frequency * t0), cs = std::cos(params_.disturbance_frequency * t0);
    auto advance_half_substep = [&] {
      const double s2 = sn * rot_cos_ + cs * rot_sin_;
      cs = cs * rot_cos_ - sn * rot_sin_;
      sn = s2;
      return A * sn;
    };
    double d_start = A * sn;
    for (int64_t i = 0; i < n; ++i) {
      const double d_mid = advance_half_substep();
      const double d_end = advance_half_substep();
      const plant::State k1 = plant::derivative(coefficients_, x_, u, d_start);
      const plant::State k2 = plant::derivative(coefficients_, axpy(x_, 0.5 * h, k1), u, d_mid);
      const plant::State k3 = plant::derivative(coefficients_, axpy(x_, 0.5 * h, k2), u, d_mid);
      const plant::State k4 = plant::derivative(coefficients_, axpy(x_, h, k3), u, d_end);
      d_start = d_end;
      for (int j = 0; j < 4; ++j) x_[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    for (int j = 0; j < 4; ++j)
      if (!(std::fabs(x_[j]) <= params_.divergence_limit))
        return StepStatus::diverged(fmt::format("plant state {} = {} exceeds the divergence limit {}", kStateNames[j],
                                                x_[j], params_.divergence_limit));
  }
  const plant::VehicleParams& p = vehicle_;
  msg::PlantState& s = out_.sample();
  s.delta_f(x_[plant::kDelta]);
  s.beta(x_[plant::kBeta]);
  s.yaw_rate(x_[plant::kYawRate]);
  s.delta_f_dot(x_[plant::kDeltaDot]);
  s.tau_motor(applied_torque_);
  s.tau_align(plant::self_aligning_torque(p, x_));
  s.tau_friction(plant::friction_torque(p, x_[plant::kDeltaDot]));
  s.disturbance(disturbance(ctx.time));
  return StepStatus::ok();
}

}  // namespace sbw
