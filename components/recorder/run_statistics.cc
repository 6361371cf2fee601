#include "recorder/run_statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sbw {

void RunStatistics::add(double t, double period, double chi_1, double mu, double e, double u_m, double rho_min,
                        double rho_max, double settle_time) {
  const double bound = (chi_1 >= 0 ? rho_max : rho_min) * mu;
  // A row without a valid bound (real time: no reference received) counts as a violation.
  const double ratio = bound > 0 ? std::fabs(chi_1) / bound : std::numeric_limits<double>::infinity();
  if (std::isfinite(ratio)) max_funnel_ratio = std::max(max_funnel_ratio, ratio);
  if (!(ratio < 1.0)) {
    if (funnel_violations == 0) first_violation_time = t;
    ++funnel_violations;
    time_outside_funnel += period;
  }
  control_energy += u_m * u_m * period;
  if (rows > 0) chattering += std::fabs(u_m - previous_u_m_);
  previous_u_m_ = u_m;
  sum_sq_ += e * e;
  max_abs_error = std::max(max_abs_error, std::fabs(e));
  if (t >= settle_time) {
    sum_sq_after_ += e * e;
    ++rows_after_;
    max_abs_error_after = std::max(max_abs_error_after, std::fabs(e));
  }
  peak_abs_u_m = std::max(peak_abs_u_m, std::fabs(u_m));
  ++rows;
  last_time = t;
}

void RunStatistics::finalize() {
  rms_error = rows > 0 ? std::sqrt(sum_sq_ / static_cast<double>(rows)) : 0.0;
  rms_error_after = rows_after_ > 0 ? std::sqrt(sum_sq_after_ / static_cast<double>(rows_after_)) : 0.0;
  latency = percentiles(latency_us);
}

}  // namespace sbw
