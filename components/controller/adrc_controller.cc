#include "controller/adrc_controller.h"

#include <algorithm>

namespace sbw {

AdrcController::AdrcController(std::string name, const Params& params, const BuildContext&)
    : Component(std::move(name)),
      params_(params),
      missed_measurement_(params.missed_inputs == MissedInputs::kPredict),
      missed_reference_(params.missed_inputs == MissedInputs::kPredict) {}

void AdrcController::reset() {
  missed_measurement_.reset();
  missed_reference_.reset();
  first_ = true;
  z1_ = z2_ = z3_ = 0;
}

StepStatus AdrcController::step(const StepContext& ctx) {
  const Params& P = params_;
  const msg::Reference& ref = missed_reference_.at(reference_.get(), ctx);
  const msg::Measurement& m = measurement_.get();
  if (first_) z1_ = m.y();  // start the observer on the measurement
  const double y = missed_measurement_.y(m, z1_);
  missed_measurement_.remember_innovation(y - z1_);
  const double wc = P.controller_bandwidth;
  const double u0 = wc * wc * (ref.y_d() - z1_) + 2.0 * wc * (ref.y_d_dot() - z2_) + ref.y_d_ddot();
  double u = (u0 - z3_) / P.b0;
  if (P.torque_limit > 0) u = std::clamp(u, -P.torque_limit, P.torque_limit);
  out_.sample().u_m(u);

  // Advance the ESO over the period with y and u held.
  const double wo = P.observer_bandwidth;
  const double b1 = 3.0 * wo, b2 = 3.0 * wo * wo, b3 = wo * wo * wo;
  const double h = ctx.period / static_cast<double>(P.eso_substeps);
  for (int64_t i = 0; i < P.eso_substeps; ++i) {
    const double e = y - z1_;
    const double d1 = z2_ + b1 * e, d2 = z3_ + b2 * e + P.b0 * u, d3 = b3 * e;
    z1_ += h * d1;
    z2_ += h * d2;
    z3_ += h * d3;
  }
  first_ = false;
  return StepStatus::ok();
}

}  // namespace sbw
