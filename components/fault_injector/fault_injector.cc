#include "fault_injector/fault_injector.h"

namespace sbw {

FaultInjectorComponent::FaultInjectorComponent(std::string name, const Params&, const BuildContext& ctx)
    : Component(std::move(name)), faults_(ctx.faults) {
  if (!faults_) return;
  // Faults name the deployment's topic: the port's, unless the deployment remaps it.
  for (const FaultInstance* f : faults_->on(FaultCategory::kActuator, ctx.topic_of("actuation"))) {
    faults_->claim(*f);
    applied_.push_back({f, f->kind->actuator(*f->spec->params), 0.0});
  }
}

void FaultInjectorComponent::reset() {
  previous_u_ = 0;
  for (Applied& a : applied_) a.stuck_value = 0;
}

StepStatus FaultInjectorComponent::step(const StepContext& ctx) {
  const double u_m = command_.get().u_m();
  ActuatorTerms terms;
  for (Applied& a : applied_) {
    a.level = a.fault->schedule.level(ctx.step);
    if (a.level == 0) continue;
    a.onset = a.fault->schedule.onset(ctx.step);
    a.effect->affine(terms, a.level, static_cast<double>(ctx.step - a.onset) * faults_->period());
  }
  double u = terms.eta * u_m + terms.u_k;  // eq. (6)
  for (Applied& a : applied_) {
    if (a.level == 0) continue;
    if (a.onset == ctx.step) a.stuck_value = previous_u_;
    u = a.effect->after(u, a.level, a.stuck_value);
  }
  msg::Actuation& out = out_.sample();
  out.u(u);
  out.eta(terms.eta);
  out.u_k(terms.u_k);
  previous_u_ = u;
  return StepStatus::ok();
}

}  // namespace sbw
