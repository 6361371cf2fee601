#pragma once
// Accumulates the figures of merit of a run (runtime/run_results.h,
// RunMetrics) step by step, from exactly the values the run_metrics
// component publishes on its Tracking topic and the command.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "runtime/run_results.h"

namespace sbw {

class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(double settle_time = 0) { m_.settle_time = settle_time; }

  // One step at time t: the funnel ratio (>= 1 or not finite: outside), the
  // tracking error e = delta_f - y_d and the command u_m.
  void add(double t, double period, double funnel_ratio, double tracking_error, double u_m);
  // The observer's error x_hat_1 - delta_f of one step.
  void add_observer_error(double err) {
    observer_sum_sq_ += err * err;
    ++observer_steps_;
  }
  // |delta_f - delta_f of the golden run| of one step.
  void add_golden_deviation(double d) {
    golden_max_ = std::max(golden_max_, d);
    has_golden_ = true;
  }
  // Real time: sensor sample published -> applied torque published, one step [us].
  void add_latency(float us) { latency_us_.push_back(us); }
  // The figures so far (RMS and percentiles computed here).
  RunMetrics result() const;

 private:
  RunMetrics m_;
  double sum_sq_ = 0, sum_sq_after_ = 0;
  double previous_u_m_ = 0;
  int64_t steps_after_ = 0;
  std::vector<float> latency_us_;
  double observer_sum_sq_ = 0;
  int64_t observer_steps_ = 0;
  double golden_max_ = 0;
  bool has_golden_ = false;
};

}  // namespace sbw
