#pragma once
// run_metrics: the tracking error against the prescribed funnel, every step,
// and the run's figures of merit (summary.json: max |chi_1|/mu, violations,
// RMS and peak errors, control energy, chattering; end-to-end latency in real
// time). The run's verdict (held / violated) is read from these figures.
//
// Ports
// | port        | dir | topic       | type            | timing |
// |-------------|-----|-------------|-----------------|--------|
// | reference   | in  | reference   | Reference       | same step: y_d, mu |
// | measurement | in  | measurement | Measurement     | same step: y |
// | plant_state | in  | plant_state | PlantState      | same step: delta_f (the true angle) |
// | command     | in  | command     | ActuatorCommand | same step: u_m |
// | actuation   | in  | actuation   | Actuation       | same step: its publication time (latency) |
// | estimate    | in  | estimate    | StateEstimate   | same step, optional: x_hat_1 (observer error) |
// | tracking    | out | tracking    | Tracking        | every step: chi_1 |
//
//   chi_1 = y - y_d,  e = delta_f - y_d
//   funnel ratio = |chi_1| / (rho mu), rho = rho_max if chi_1 >= 0 else rho_min (eq. 12);
//   outside the funnel when the ratio is >= 1 or there is no valid bound (mu <= 0).
//   Errors "after settling" are over t >= settle_time.
//   Per window of every fault of the deployment: the same figures inside the
//   window, and the recovery time from the onset until |e| <= recovery_band
//   for good (faults/fault_windows.h).
//   The run's files (BuildContext::files, not parameters: they are not part of
//   what is simulated): "golden", a file of delta_f per step (little-endian
//   doubles) of the same run without faults, gives golden_deviation =
//   max |delta_f - golden|; "save_trajectory" writes this run's delta_f so
//   (campaigns: the golden run of each variant).

#include <memory>
#include <string>
#include <vector>

#include "metrics/fault_windows.h"
#include "metrics/metrics_accumulator.h"
#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/registry.h"

namespace sbw {

class RunMetricsComponent final : public Component {
 public:
  struct Params {
    double settle_time = 10.0;  // [s]
    double rho_min = 1.0;       // funnel shape (eq. 12)
    double rho_max = 1.0;
    double recovery_band = 0.005;  // [rad]

    template <class V>
    void visit(V& v) {
      v("settle_time", settle_time, non_negative());
      v("rho_min", rho_min, positive());
      v("rho_max", rho_max, positive());
      v("recovery_band", recovery_band, positive());
    }
  };

  RunMetricsComponent(std::string name, const Params& params, const BuildContext& ctx);
  StepStatus step(const StepContext& ctx) override;
  void reset() override;
  StepStatus finish() override;
  void write_results(RunResults& results) const override;

 private:
  Params params_;
  MetricsAccumulator metrics_;
  std::shared_ptr<const FaultSet> faults_;
  FaultWindows windows_;
  std::vector<double> golden_;      // delta_f per step of the golden run
  std::string save_trajectory_;     // "" = none
  std::vector<double> trajectory_;  // this run's, if saved
  InputPort<msg::Reference>& reference_ = declare_input<msg::Reference>("reference", Delay::kSameStep);
  InputPort<msg::Measurement>& measurement_ = declare_input<msg::Measurement>("measurement", Delay::kSameStep);
  InputPort<msg::PlantState>& plant_state_ = declare_input<msg::PlantState>("plant_state", Delay::kSameStep);
  InputPort<msg::ActuatorCommand>& command_ = declare_input<msg::ActuatorCommand>("command", Delay::kSameStep);
  InputPort<msg::Actuation>& actuation_ = declare_input<msg::Actuation>("actuation", Delay::kSameStep);
  InputPort<msg::StateEstimate>& estimate_ = declare_input<msg::StateEstimate>(
      "estimate", Delay::kSameStep, msg::StateEstimate{}, WhenStale::kKeepLast, Wiring::kOptional);
  OutputPort<msg::Tracking>& out_ = declare_output<msg::Tracking>("tracking");
};

}  // namespace sbw
