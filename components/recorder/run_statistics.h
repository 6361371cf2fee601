#pragma once
// Figures of merit of one run, accumulated row by row from exactly the
// values written to recording.csv (so they can be recomputed from the file).

#include <cstdint>
#include <limits>
#include <vector>

#include "runtime/timing_summary.h"

namespace sbw {

struct RunStatistics {
  // Funnel (eq. 12): -rho_min mu < chi_1 < rho_max mu, chi_1 = y - y_d.
  double max_funnel_ratio = 0;       // max |chi_1| / (rho mu) over the run, rho on the side of chi_1
  int64_t funnel_violations = 0;     // rows with the ratio >= 1
  double first_violation_time = -1;  // [s], -1 if none
  // Tracking error e = delta_f - y_d (true angle).
  double rms_error = 0, max_abs_error = 0;
  double rms_error_after = 0, max_abs_error_after = 0;  // for t >= settle_time
  double peak_abs_u_m = 0;
  double time_outside_funnel = 0;  // [s]: violating rows x period
  double control_energy = 0;       // integral of u_m^2 dt [N^2 m^2 s]
  double chattering = 0;           // total variation of u_m, sum |u_m(k) - u_m(k-1)| [N m]
  int64_t rows = 0;
  double last_time = 0;
  // Real-time mode: sensor sample published -> applied torque published, per step [us].
  std::vector<float> latency_us;
  Percentiles latency;

  void add(double t, double period, double chi_1, double mu, double tracking_error, double u_m, double rho_min,
           double rho_max, double settle_time);
  void finalize();

 private:
  double sum_sq_ = 0, sum_sq_after_ = 0;
  double previous_u_m_ = 0;
  int64_t rows_after_ = 0;
};

}  // namespace sbw
