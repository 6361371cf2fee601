#include "controller/pid_controller.h"

#include <algorithm>

namespace sbw {

PidController::PidController(std::string name, const Params& params, const BuildContext&)
    : Component(std::move(name)), params_(params), missed_reference_(params.missed_inputs == MissedInputs::kPredict) {}

void PidController::reset() {
  first_ = true;
  previous_error_ = derivative_ = integral_ = 0;
  missed_reference_.reset();
}

StepStatus PidController::step(const StepContext& ctx) {
  const Params& P = params_;
  const double T = ctx.period;
  const msg::Reference& ref = missed_reference_.at(reference_.get(), ctx);
  const double e = ref.y_d() - measurement_.get().y();
  if (first_) previous_error_ = e;  // no derivative kick at k = 0
  derivative_ = (P.derivative_filter * derivative_ + P.kd * (e - previous_error_)) / (P.derivative_filter + T);
  const double v = P.kp * e + integral_ + derivative_ + P.feedforward * ref.y_d_ddot();
  const double u = P.torque_limit > 0 ? std::clamp(v, -P.torque_limit, P.torque_limit) : v;
  out_.sample().u_m(u);
  integral_ += T * (P.ki * e + (u - v) / P.tracking_time);
  previous_error_ = e;
  first_ = false;
  return StepStatus::ok();
}

}  // namespace sbw
