// The one place where built-in fault kinds are registered.
#include "faults/fault_kinds.h"

#include "faults/actuator_faults.h"
#include "faults/delivery_faults.h"
#include "faults/environment_faults.h"
#include "faults/timing_faults.h"

namespace sbw {

void register_fault_kinds(ComponentRegistry& r) {
  using namespace faults;
  constexpr auto actuator = FaultCategory::kActuator;
  r.add_fault_kind<ActuatorEffectiveness>("actuator.effectiveness", actuator,
                                          "u = eta u_m + u_k (the paper's fault, eq. 6-7)");
  r.add_fault_kind<ActuatorTotalLoss>("actuator.total_loss", actuator, "no torque at all");
  r.add_fault_kind<ActuatorStuck>("actuator.stuck", actuator, "the torque stays at its value before the window");
  r.add_fault_kind<ActuatorSaturation>("actuator.saturation", actuator, "|u| <= limit");
  r.add_fault_kind<ActuatorDrift>("actuator.drift", actuator, "a bias growing in time: u_k += rate tau");
  r.add_fault_kind<ActuatorOscillatingBias>("actuator.oscillating_bias", actuator, "u_k += A sin(w tau)");
  constexpr auto sensor = FaultCategory::kSensor;
  r.add_fault_kind<SensorBias>("sensor.bias", sensor, "v + bias");
  r.add_fault_kind<SensorScale>("sensor.scale", sensor, "v factor");
  r.add_fault_kind<SensorDrift>("sensor.drift", sensor, "v + rate tau");
  r.add_fault_kind<SensorNoise>("sensor.noise", sensor, "v + std n, a seeded Gaussian noise burst");
  r.add_fault_kind<SensorFreeze>("sensor.freeze", sensor, "the last value before the window, repeated");
  r.add_fault_kind<SensorSpike>("sensor.spike", sensor, "v +- amplitude with a probability per step");
  r.add_fault_kind<SensorQuantization>("sensor.quantization", sensor, "resolution round(v / resolution)");
  constexpr auto comm = FaultCategory::kCommunication;
  r.add_fault_kind<CommunicationDrop>("communication.drop", comm, "samples lost (probability): the consumer holds");
  r.add_fault_kind<CommunicationDelay>("communication.delay", comm, "the sample of n steps before");
  r.add_fault_kind<CommunicationDuplicate>("communication.duplicate", comm,
                                           "every sample twice (the copy is discarded)");
  r.add_fault_kind<CommunicationStale>("communication.stale", comm, "one old sample repeated for the window");
  r.add_fault_kind<CommunicationCorrupt>("communication.corrupt", comm, "one field NaN or a bit flipped");
  r.add_fault_kind<CommunicationReorder>("communication.reorder", comm, "every other sample after the next");
  constexpr auto timing = FaultCategory::kTiming;
  r.add_fault_kind<TimingOverrun>("timing.overrun", timing, "extra compute time in the component's step");
  r.add_fault_kind<TimingSkip>("timing.skip", timing, "the component skips its steps");
  constexpr auto env = FaultCategory::kEnvironment;
  r.add_fault_kind<EnvironmentCorneringStiffness>("environment.cornering_stiffness", env, "C_f, C_r times factor");
  r.add_fault_kind<EnvironmentSpeed>("environment.speed", env, "a step of the vehicle speed");
  r.add_fault_kind<EnvironmentFriction>("environment.friction", env, "the rack's Coulomb friction times factor");
}

}  // namespace sbw
