#pragma once
// What components contribute to a run's results (summary.json), beyond the
// outcome: the figures of merit of the run (from run_metrics) and what was
// recorded (from the recorder). Components fill it in write_results(); the
// application serialises it once (run/result_json.h), in one process and
// across the processes of a distributed run, without knowing who wrote it.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace sbw {

// Nearest-rank percentiles of a sample of measurements.
struct Percentiles {
  double p50 = 0, p99 = 0, max = 0;
  int64_t count = 0;
};

// One window of one fault: how the loop did while it was active, and how
// long the error took to come back after its onset.
struct FaultWindowMetrics {
  std::string fault;
  int64_t index = 0;                                 // 0, 1, ... within the run
  double start = 0, end = 0;                         // [s], the window [start, end)
  double rms_error = 0, max_abs_error = 0, iae = 0;  // of e = delta_f - y_d in the window
  double max_funnel_ratio = 0;
  int64_t violations = 0;  // steps outside the funnel in the window
  // From the onset until |e| is back within the recovery band for good (until
  // the fault's next onset or the end of the run) [s]; 0: never left it;
  // -1: not back by then.
  double recovery_time = 0;
};

// Figures of merit of one run, from exactly the values of the Tracking topic
// and the command (so they can be recomputed from recording.csv).
struct RunMetrics {
  // Funnel (eq. 12): -rho_min mu < chi_1 < rho_max mu, chi_1 = y - y_d.
  double max_funnel_ratio = 0;       // max |chi_1| / (rho mu) over the run, rho on the side of chi_1
  int64_t funnel_violations = 0;     // steps with the ratio >= 1
  double first_violation_time = -1;  // [s], -1 if none
  double time_outside_funnel = 0;    // [s]: violating steps x period
  // Tracking error e = delta_f - y_d (true angle).
  double rms_error = 0, max_abs_error = 0;
  double rms_error_after = 0, max_abs_error_after = 0;  // for t >= settle_time
  double settle_time = 0;
  double iae = 0;  // integral of |e| dt [rad s]
  double peak_abs_u_m = 0;
  double control_energy = 0;  // integral of u_m^2 dt [N^2 m^2 s]
  double chattering = 0;      // total variation of u_m, sum |u_m(k) - u_m(k-1)| [N m]
  int64_t steps = 0;          // steps measured
  double last_time = 0;
  // Real-time mode: sensor sample published -> applied torque published, per step [us].
  Percentiles latency_us;
  double observer_error_rms = -1;           // RMS of x_hat_1 - delta_f; -1: no estimate
  double golden_deviation = -1;             // max |delta_f - delta_f of the golden run|; -1: no golden run given
  double recovery_band = 0;                 // [rad], for FaultWindowMetrics::recovery_time
  std::vector<FaultWindowMetrics> windows;  // every window of every fault, by fault then time

  bool held() const { return funnel_violations == 0; }
};

struct RecordingResult {
  std::string path;
  std::string format = "csv";
  int64_t rows = 0;
};

// One fault of the run: when it was active and how often it acted on a delivery.
struct FaultReport {
  std::string kind;
  std::string target;
  int64_t active_steps = 0;
  int64_t delivery_events = 0;  // sensor, communication: deliveries it changed, dropped or rejected (all consumers)
};

struct RunResults {
  std::optional<RunMetrics> metrics;
  std::optional<RecordingResult> recording;
  std::map<std::string, FaultReport> faults;  // by fault name
};

}  // namespace sbw
