#include "reference/reference.h"

#include <cmath>

namespace sbw {

void ReferenceComponent::Params::validate(const ConfigLocation& where) const {
  if (mu_0 < mu_inf) throw_config_error(where, "mu_0 must be >= mu_inf (the funnel narrows)");
}

ReferenceComponent::ReferenceComponent(std::string name, const Params& params, const BuildContext&)
    : Component(std::move(name)), params_(params) {
  shape_ = params.shape;
}

StepStatus ReferenceComponent::step(const StepContext& ctx) {
  const double t = ctx.time;
  const double a = params_.amplitude;
  const double w = params_.frequency;
  double y = 0, yd = 0, ydd = 0;
  switch (shape_) {
    case Shape::kSine:
      y = a * std::sin(w * t);
      yd = a * w * std::cos(w * t);
      ydd = -a * w * w * std::sin(w * t);
      break;
    case Shape::kCosine:
      y = a * std::cos(w * t);
      yd = -a * w * std::sin(w * t);
      ydd = -a * w * w * std::cos(w * t);
      break;
    case Shape::kConstant:
      break;
  }
  const double decay = std::exp(-params_.mu_rate * t);
  msg::Reference& r = out_.sample();
  r.y_d(params_.offset + y);
  r.y_d_dot(yd);
  r.y_d_ddot(ydd);
  r.mu((params_.mu_0 - params_.mu_inf) * decay + params_.mu_inf);
  r.mu_dot(-params_.mu_rate * (params_.mu_0 - params_.mu_inf) * decay);
  r.mu_ddot(params_.mu_rate * params_.mu_rate * (params_.mu_0 - params_.mu_inf) * decay);
  return StepStatus::ok();
}

}  // namespace sbw
