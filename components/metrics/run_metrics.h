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
// | tracking    | out | tracking    | Tracking        | every step: chi_1 |
//
//   chi_1 = y - y_d,  e = delta_f - y_d
//   funnel ratio = |chi_1| / (rho mu), rho = rho_max if chi_1 >= 0 else rho_min (eq. 12);
//   outside the funnel when the ratio is >= 1 or there is no valid bound (mu <= 0).
//   Errors "after settling" are over t >= settle_time.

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

    template <class V>
    void visit(V& v) {
      v("settle_time", settle_time, non_negative());
      v("rho_min", rho_min, positive());
      v("rho_max", rho_max, positive());
    }
  };

  RunMetricsComponent(std::string name, const Params& params, const BuildContext& ctx);
  StepStatus step(const StepContext& ctx) override;
  void reset() override { metrics_ = MetricsAccumulator(params_.settle_time); }
  void write_results(RunResults& results) const override { results.metrics = metrics_.result(); }

 private:
  Params params_;
  MetricsAccumulator metrics_;
  InputPort<msg::Reference>& reference_ = declare_input<msg::Reference>("reference", Delay::kSameStep);
  InputPort<msg::Measurement>& measurement_ = declare_input<msg::Measurement>("measurement", Delay::kSameStep);
  InputPort<msg::PlantState>& plant_state_ = declare_input<msg::PlantState>("plant_state", Delay::kSameStep);
  InputPort<msg::ActuatorCommand>& command_ = declare_input<msg::ActuatorCommand>("command", Delay::kSameStep);
  InputPort<msg::Actuation>& actuation_ = declare_input<msg::Actuation>("actuation", Delay::kSameStep);
  OutputPort<msg::Tracking>& out_ = declare_output<msg::Tracking>("tracking");
};

}  // namespace sbw
