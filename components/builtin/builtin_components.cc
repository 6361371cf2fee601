// The one place where built-in component types are registered.
#include "builtin/builtin.h"
#include "controller/adrc_controller.h"
#include "builtin/observer_agreement.h"
#include "controller/pid_controller.h"
#include "controller/ppc_backstepping_controller.h"
#include "fault_injector/fault_injector.h"
#include "faults/fault_kinds.h"
#include "metrics/run_metrics.h"
#include "observer/fuzzy_observer.h"
#include "plant/plant.h"
#include "recorder/recorder.h"
#include "reference/reference.h"
#include "relay/relay.h"
#include "sensor/sensor.h"

namespace sbw {

const ComponentRegistry& builtin_components() {
  static const ComponentRegistry registry = [] {
    ComponentRegistry r;
    r.add<ReferenceComponent>("reference", "driver command y_d(t) and the prescribed bound mu(t)");
    r.add<PlantComponent>("plant", "SBW actuator + 2-DOF vehicle, eq. (1)-(4), RK4 substeps");
    r.add<SensorComponent>("sensor", "measured steering angle with optional noise/quantization");
    r.add<FuzzyObserverComponent>("fuzzy_observer", "fuzzy state observer, eq. (20), 4 or 2 states");
    r.add<PpcBacksteppingController>("ppc_controller", "prescribed-performance adaptive fuzzy FTC, eq. (25)-(59)");
    r.add<AdrcController>("adrc_controller", "baseline linear ADRC: extended state observer + PD");
    r.add<PidController>("pid_controller", "baseline PID with filtered derivative and anti-windup");
    r.add<FaultInjectorComponent>("fault_injector", "the actuator: applies the actuator faults, eq. (6)-(7)");
    r.add<RunMetricsComponent>("run_metrics", "tracking error against the funnel, the run's figures of merit",
                               ComponentRole::kObserver);
    r.add<RecorderComponent>("recorder", "topics to recording.csv (default: every topic)", ComponentRole::kObserver);
    r.add<RelayComponent>("relay", "out = in + 1: transport tests and the DDS ping-pong benchmark");
    r.add_check(check_observer_agreement);
    register_fault_kinds(r);
    return r;
  }();
  return registry;
}

}  // namespace sbw
