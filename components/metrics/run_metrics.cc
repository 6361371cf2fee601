#include "metrics/run_metrics.h"

#include <cmath>
#include <limits>

namespace sbw {

RunMetricsComponent::RunMetricsComponent(std::string name, const Params& params, const BuildContext&)
    : Component(std::move(name)), params_(params), metrics_(params.settle_time) {}

StepStatus RunMetricsComponent::step(const StepContext& ctx) {
  const msg::Reference& ref = reference_.get();
  const double chi_1 = measurement_.get().y() - ref.y_d();
  const double e = plant_state_.get().delta_f() - ref.y_d();
  const double bound = (chi_1 >= 0 ? params_.rho_max : params_.rho_min) * ref.mu();
  // No valid bound (real time: no reference received yet) counts as outside.
  const double ratio = bound > 0 ? std::fabs(chi_1) / bound : std::numeric_limits<double>::infinity();
  metrics_.add(ctx.time, ctx.period, ratio, e, command_.get().u_m());
  // Real-time mode stamps publication times: end-to-end latency of this step's
  // sensor sample to its applied torque (both from step k, same host clock).
  const msg::SampleHeader& sensed = measurement_.get().header();
  const msg::SampleHeader& applied = actuation_.get().header();
  if (sensed.publish_time_ns() > 0 && applied.publish_time_ns() > 0 && sensed.step() == ctx.step &&
      applied.step() == ctx.step)
    metrics_.add_latency(static_cast<float>(applied.publish_time_ns() - sensed.publish_time_ns()) * 1e-3f);
  out_.sample().chi_1(chi_1);
  return StepStatus::ok();
}

}  // namespace sbw
