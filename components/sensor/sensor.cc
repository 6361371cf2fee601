#include "sensor/sensor.h"

#include <cmath>

namespace sbw {

SensorComponent::SensorComponent(std::string name, const Params& params, const BuildContext& ctx)
    : Component(std::move(name)), params_(params), seed_(ctx.seed), rng_(ctx.seed) {}

StepStatus SensorComponent::step(const StepContext&) {
  double y = plant_state_.get().delta_f();
  if (params_.noise_std > 0) y += params_.noise_std * rng_.gaussian();
  if (params_.quantization > 0) y = params_.quantization * std::round(y / params_.quantization);
  out_.sample().y(y);
  return StepStatus::ok();
}

}  // namespace sbw
