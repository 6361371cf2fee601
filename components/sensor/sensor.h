#pragma once
// sensor: the measured output y = delta_f (eq. 5), optionally with seeded
// Gaussian noise and quantization.
//
// Ports
// | port        | dir | topic       | type        | timing |
// |-------------|-----|-------------|-------------|--------|
// | plant_state | in  | plant_state | PlantState  | same step |
// | measurement | out | measurement | Measurement | every step |
//
//   y(k) = q * round((delta_f(k) + sigma * n(k)) / q),  n(k) ~ N(0, 1) from
//   the component's seed; sigma = noise_std, q = quantization (0 = none).

#include "runtime/component.h"
#include "runtime/config.h"
#include "runtime/registry.h"
#include "runtime/rng.h"

namespace sbw {

class SensorComponent final : public Component {
 public:
  struct Params {
    double noise_std = 0.0;     // [rad]
    double quantization = 0.0;  // resolution [rad], 0 = none

    template <class V>
    void visit(V& v) {
      v("noise_std", noise_std, non_negative());
      v("quantization", quantization, non_negative());
    }
  };

  SensorComponent(std::string name, const Params& params, const BuildContext& ctx);
  StepStatus step(const StepContext& ctx) override;
  void reset() override { rng_ = Rng(seed_); }

 private:
  Params params_;
  uint64_t seed_;
  Rng rng_;
  InputPort<msg::PlantState>& plant_state_ = declare_input<msg::PlantState>("plant_state", Delay::kSameStep);
  OutputPort<msg::Measurement>& out_ = declare_output<msg::Measurement>("measurement");
};

}  // namespace sbw
