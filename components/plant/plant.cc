#include "plant/plant.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "plant/cosine_near.h"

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

namespace {
// Finds a vehicle parameter by its key (a ParamChange names it).
struct FindVehicleParam {
  const std::string& key;
  double* found = nullptr;
  template <class T>
  void operator()(const char* name, T& value, Check<T> = {}) {
    if constexpr (std::is_same_v<T, double>)
      if (key == name) found = &value;
  }
};
}  // namespace

PlantComponent::PlantComponent(std::string name, const Params& params, const BuildContext& ctx)
    : Component(std::move(name)),
      params_(params),
      faults_(ctx.faults),
      vehicle_(params.vehicle),
      coefficients_(params.vehicle) {
  if (faults_)
    for (const FaultInstance* f : faults_->on(FaultCategory::kEnvironment, ctx.name)) {
      faults_->claim(*f);
      Environment e{f, {}, 0.0};
      for (const ParamChange& c : f->kind->environment(*f->spec->params)->changes()) {
        FindVehicleParam find{c.param};
        vehicle_.visit(find);
        if (find.found == nullptr)
          throw_config_error(f->spec->where, fmt::format("the plant has no vehicle parameter '{}'", c.param));
        e.changes.push_back({find.found, c.op, c.value});
      }
      environment_.push_back(std::move(e));
    }
  const double half_substep =
      static_cast<double>(ctx.period_ns * ctx.every) * 1e-9 / static_cast<double>(params.substeps) / 2.0;
  rot_sin_ = std::sin(params.disturbance_frequency * half_substep);
  rot_cos_ = std::cos(params.disturbance_frequency * half_substep);
  reset();
}

void PlantComponent::reset() {
  std::copy(params_.initial_state.begin(), params_.initial_state.end(), x_.begin());
  applied_torque_ = 0;
  vehicle_ = params_.vehicle;
  coefficients_ = plant::Coefficients(vehicle_);
  for (Environment& e : environment_) e.level = 0;
}

void PlantComponent::apply_environment(int64_t k) {
  bool changed = false;
  for (Environment& e : environment_) {
    const double level = e.fault->schedule.level(k);
    changed |= level != e.level;
    e.level = level;
  }
  if (!changed) return;
  vehicle_ = params_.vehicle;  // the Change pointers point into vehicle_
  for (const Environment& e : environment_) {
    if (e.level == 0) continue;
    for (const Change& c : e.changes) {
      const double faulty = c.op == ParamChange::Op::kScale ? *c.param * c.value : c.value;
      *c.param = e.level >= 1.0 ? faulty : *c.param + e.level * (faulty - *c.param);
    }
  }
  coefficients_ = plant::Coefficients(vehicle_);
}

double PlantComponent::disturbance(double t) const {
  return params_.disturbance_amplitude * std::sin(params_.disturbance_frequency * t);
}

StepStatus PlantComponent::step(const StepContext& ctx) {
  if (ctx.step > 0) {
    if (!environment_.empty()) apply_environment(ctx.step - 1);  // the parameters over [t_{k-1}, t_k]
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
    const plant::CosineNear cos_delta(x_[plant::kDelta]);  // one sin/cos pair per period for all stages
    auto f = [&](const plant::State& x, double d) {
      return plant::derivative(coefficients_, x, cos_delta(x[plant::kDelta]), u, d);
    };
    for (int64_t i = 0; i < n; ++i) {
      const double d_mid = advance_half_substep();
      const double d_end = advance_half_substep();
      const plant::State k1 = f(x_, d_start);
      const plant::State k2 = f(axpy(x_, 0.5 * h, k1), d_mid);
      const plant::State k3 = f(axpy(x_, 0.5 * h, k2), d_mid);
      const plant::State k4 = f(axpy(x_, h, k3), d_end);
      d_start = d_end;
      for (int j = 0; j < 4; ++j) x_[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
    }
    for (int j = 0; j < 4; ++j)
      if (!(std::fabs(x_[j]) <= params_.divergence_limit))
        return StepStatus::diverged(fmt::format("plant state {} = {:.6g} exceeds the divergence limit {:g}",
                                                kStateNames[j], x_[j], params_.divergence_limit));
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
