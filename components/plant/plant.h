#pragma once
// plant: the steer-by-wire vehicle of eq. (4), Table 1.
//
// Ports
// | port        | dir | topic       | type       | timing |
// |-------------|-----|-------------|------------|--------|
// | actuation   | in  | actuation   | Actuation  | delayed (u(k-1)); initial and fail-safe u = 0 |
// | plant_state | out | plant_state | PlantState | every step: x(k) |
//
// x(0) is the configured initial state (section 5: delta_f = 0.1 rad, rest 0).
// For k > 0, x(k) is x(k-1) integrated over one period with the torque
// u(k-1) held (zero-order hold), by `substeps` fixed RK4 steps. The
// disturbance d(t) = A sin(w t) of eq. (5) (section 5: A = 5, w = 0.5) is
// evaluated at the RK4 stage times. Optional torque saturation |u| <= limit.
// A state beyond `divergence_limit` (or not finite) ends the run as diverged.
// Environment faults (`faults:` with target this plant: cornering stiffness,
// speed, friction) change the vehicle parameters from the period after the
// step they become active, held over the period like the torque.

#include <memory>
#include <vector>

#include "plant/vehicle_model.h"
#include "runtime/component.h"
#include "runtime/fault_set.h"
#include "runtime/config.h"
#include "runtime/registry.h"

namespace sbw {

class PlantComponent final : public Component {
 public:
  struct Params {
    plant::VehicleParams vehicle;
    std::vector<double> initial_state = {0.1, 0.0, 0.0, 0.0};
    int64_t substeps = 10;
    double disturbance_amplitude = 5.0;  // [rad/s^2]
    double disturbance_frequency = 0.5;  // [rad/s]
    double torque_limit = 0.0;           // |u| <= limit [N m]; 0 = no saturation
    double divergence_limit = 100.0;     // any |x_i| above this: diverged

    template <class V>
    void visit(V& v) {
      v("vehicle", vehicle);
      v("initial_state", initial_state);
      v("substeps", substeps, int_between(1, 10000));
      v("disturbance_amplitude", disturbance_amplitude);
      v("disturbance_frequency", disturbance_frequency, non_negative());
      v("torque_limit", torque_limit, non_negative());
      v("divergence_limit", divergence_limit, positive());
    }
    void validate(const ConfigLocation& where) const;
  };

  PlantComponent(std::string name, const Params& params, const BuildContext& ctx);
  StepStatus step(const StepContext& ctx) override;
  void reset() override;

  const plant::State& state() const { return x_; }

 private:
  double disturbance(double t) const;
  // Puts the vehicle parameters of step k (environment faults applied) into
  // vehicle_ and its coefficients; only when a fault's level changed.
  void apply_environment(int64_t k);

  Params params_;
  std::shared_ptr<const FaultSet> faults_;
  struct Change {
    double* param;  // the field of vehicle_ it changes
    ParamChange::Op op;
    double value;
  };
  struct Environment {
    const FaultInstance* fault;
    std::vector<Change> changes;
    double level = 0;  // its level in effect now
  };
  std::vector<Environment> environment_;
  plant::VehicleParams vehicle_;  // in effect over the current period
  plant::Coefficients coefficients_;
  plant::State x_{};
  double rot_sin_ = 0, rot_cos_ = 1;  // rotation by w h/2 for the disturbance
  double applied_torque_ = 0;
  // Fail-safe (real time, stale input): zero motor torque.
  InputPort<msg::Actuation>& actuation_ =
      declare_input<msg::Actuation>("actuation", Delay::kDelayed, msg::Actuation{}, WhenStale::kFailSafe);
  OutputPort<msg::PlantState>& out_ = declare_output<msg::PlantState>("plant_state");
};

}  // namespace sbw
