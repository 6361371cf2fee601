#include "metrics/metrics_accumulator.h"
#include "runtime/step_time.h"

#include <algorithm>
#include <cmath>

#include "runtime/timing_summary.h"

namespace sbw {

void MetricsAccumulator::add(double t, double period, double ratio, double e, double u_m) {
  if (std::isfinite(ratio)) m_.max_funnel_ratio = std::max(m_.max_funnel_ratio, ratio);
  if (!(ratio < 1.0)) {
    if (m_.funnel_violations == 0) m_.first_violation_time = round_to_ns(t);
    ++m_.funnel_violations;
    m_.time_outside_funnel += period;
  }
  m_.control_energy += u_m * u_m * period;
  if (m_.steps > 0) m_.chattering += std::fabs(u_m - previous_u_m_);
  previous_u_m_ = u_m;
  sum_sq_ += e * e;
  m_.iae += std::fabs(e) * period;
  m_.max_abs_error = std::max(m_.max_abs_error, std::fabs(e));
  if (t >= m_.settle_time) {
    sum_sq_after_ += e * e;
    ++steps_after_;
    m_.max_abs_error_after = std::max(m_.max_abs_error_after, std::fabs(e));
  }
  m_.peak_abs_u_m = std::max(m_.peak_abs_u_m, std::fabs(u_m));
  ++m_.steps;
  m_.last_time = round_to_ns(t);
}

RunMetrics MetricsAccumulator::result() const {
  RunMetrics r = m_;
  r.rms_error = m_.steps > 0 ? std::sqrt(sum_sq_ / static_cast<double>(m_.steps)) : 0.0;
  r.rms_error_after = steps_after_ > 0 ? std::sqrt(sum_sq_after_ / static_cast<double>(steps_after_)) : 0.0;
  std::vector<float> latency = latency_us_;
  r.latency_us = percentiles(latency);
  if (observer_steps_ > 0) r.observer_error_rms = std::sqrt(observer_sum_sq_ / static_cast<double>(observer_steps_));
  if (has_golden_) r.golden_deviation = golden_max_;
  return r;
}

}  // namespace sbw
