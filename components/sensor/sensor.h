#pragma once
// sensor: the measured output y = delta_f (eq. 5), optionally with seeded
// Gaussian noise and quantization.
//
// Ports
// | port        | dir | topic       | type        | timing |
// |-------------|-----|-------------|-------------|--------|
// | plant_state | in  | plant_state | PlantState  | same step (late: see late_state) |
// | measurement | out | measurement | Measurement | every step |
//
//   y(k) = q * round((delta_f(k) + sigma * n(k)) / q),  n(k) ~ N(0, 1) from
//   the component's seed; sigma = noise_std, q = quantization (0 = none).
//
// late_state (real time; in lockstep the sensor waits for the state of step k,
// and a delivery fault on plant_state there is measured as delivered):
//   skip (default) - when the plant's state of step k has not arrived by the
//     deadline, the sensor skips the step and publishes nothing: its consumers
//     hold the last measurement, know it is held and predict it
//     (runtime/missed_inputs.h);
//   measure - it measures the newest state it has and publishes that as step
//     k's measurement: an old value stamped as new, which the consumers use
//     as current; a run of those preceded a divergence
//     (docs/benchmarks/distributed-experiments.md, "The sensor's late state").

#include <string>

#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/registry.h"
#include "runtime/rng.h"

namespace sbw {

class SensorComponent final : public Component {
 public:
  struct Params {
    double noise_std = 0.0;                                                  // [rad]
    double quantization = 0.0;                                               // resolution [rad], 0 = none
    enum class LateState { kSkip, kMeasure } late_state = LateState::kSkip;  // real time

    template <class V>
    void visit(V& v) {
      v("noise_std", noise_std, non_negative());
      v("quantization", quantization, non_negative());
      v("late_state", late_state);
    }
  };

  SensorComponent(std::string name, const Params& params, const BuildContext& ctx);
  StepStatus step(const StepContext& ctx) override;
  void reset() override { rng_ = Rng(seed_); }

 private:
  Params params_;
  uint64_t seed_;
  Rng rng_;
  InputPort<msg::PlantState>& plant_state_ = declare_input<msg::PlantState>(
      "plant_state", Delay::kSameStep, msg::PlantState{},
      params_.late_state == Params::LateState::kSkip ? WhenStale::kSkipStep : WhenStale::kKeepLast);
  OutputPort<msg::Measurement>& out_ = declare_output<msg::Measurement>("measurement");
};

template <>
struct EnumNames<SensorComponent::Params::LateState> {
  using L = SensorComponent::Params::LateState;
  static constexpr std::pair<L, const char*> values[] = {{L::kSkip, "skip"}, {L::kMeasure, "measure"}};
};

}  // namespace sbw
