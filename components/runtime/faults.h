#pragma once
// Faults as data: a `faults:` entry of a deployment (name, kind, target,
// schedule, parameters) and the interfaces through which the kinds act.
// docs/faults.md lists every kind with its equation.
//
// Where each category acts:
//   actuator       in the fault injector that produces the target topic (the applied torque):
//                  u = eta u_m + u_k with eta, u_k from the affine kinds, then the others in order
//   sensor         on one field of a topic (measurement.y), where the sample is delivered to a consumer
//   communication  on a topic, where the sample is delivered to a consumer
//   timing         on a component's steps (real-time mode only)
//   environment    on the plant's parameters during the run
// Sensor and communication faults act in the consumer's input, so they give
// the same bits with the local and the DDS transport; by default they act on
// every reader of the topic that is not an observer of the run (the recorder,
// run_metrics), which record what was produced - and the recorder, next to
// it, what a consumer got.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/config.h"
#include "runtime/fault_schedule.h"
#include "runtime/topic_type.h"

namespace sbw {

class ParamsBase;

enum class FaultCategory { kActuator, kSensor, kCommunication, kTiming, kEnvironment };
const char* fault_category_name(FaultCategory c);

struct FaultSpec {
  std::string name;
  std::string kind;    // category.kind, e.g. sensor.bias
  std::string target;  // topic (actuator, communication), topic.field (sensor), component (timing, environment)
  std::vector<std::string> consumers;  // sensor, communication: the readers it acts on (empty: every non-observer)
  ScheduleSpec schedule;
  std::shared_ptr<ParamsBase> params;
  ConfigLocation where;  // the entry, for errors
  ConfigLocation target_at, schedule_at, kind_at, consumers_at;
};

// --- actuator --------------------------------------------------------------------
// The terms of u = eta u_m + u_k (eq. 6) that the affine kinds contribute to.
struct ActuatorTerms {
  double eta = 1.0;
  double u_k = 0.0;
};

class ActuatorEffect {
 public:
  virtual ~ActuatorEffect() = default;
  // Affine kinds change the terms; `level` in (0, 1], `since_onset` [s] since the window began.
  virtual void affine(ActuatorTerms& terms, double level, double since_onset) const {}
  // The others change u after it is formed; `stuck_value` is u of the step before the window.
  virtual double after(double u, double level, double stuck_value) const { return u; }
};

// --- sensor, communication ----------------------------------------------------------
// What a consumer's input delivers for the producer's sample of step `step`:
// the sample itself, a changed copy owned by the manipulator, or nullptr when
// the sample is lost (the consumer then holds the last one it got).
class SampleManipulator {
 public:
  virtual ~SampleManipulator() = default;
  virtual const void* deliver(const void* produced, int64_t step) = 0;
  // Whether deliver() may return nullptr (lose a sample): the chain then keeps
  // a copy of every sample delivered, to hold it. A kind that never loses one
  // says so and saves the copy.
  virtual bool may_lose() const { return true; }
  // Back to the state before step 0.
  virtual void reset() {}
  // Deliveries this manipulator changed, dropped or rejected so far.
  int64_t events() const { return events_; }

 protected:
  void count() { ++events_; }
  void clear_events() { events_ = 0; }

 private:
  int64_t events_ = 0;
};

// The last value a stateless field fault computed, shared by the fault's
// manipulators in one process: a second consumer of the same sample gets the
// same value without computing it again (a pure cache: same inputs, same output).
struct DeliveryMemo {
  int64_t step = -1;
  double in = 0, out = 0;
};

// What a sensor or communication fault instance knows.
struct DeliveryContext {
  const TopicType* type = nullptr;
  int field = -1;  // sensor: the target field's index in type->fields()
  const FaultSchedule* schedule = nullptr;
  uint64_t seed = 0;                   // the fault's own stream: identical for every consumer
  double period = 0;                   // base period [s]
  ConfigLocation where;                // the entry's params, for errors found when it is attached
  std::shared_ptr<DeliveryMemo> memo;  // shared by this fault's manipulators in this process
};

// --- timing ------------------------------------------------------------------------------
class TimingEffect {
 public:
  virtual ~TimingEffect() = default;
  virtual bool skip(int64_t step) const { return false; }     // the component does not run this step
  virtual int64_t extra_ns(int64_t step) const { return 0; }  // busy time added inside its step
};

// --- environment ------------------------------------------------------------------------
// A change of one named plant parameter: scaled by, or moved towards, `value` by `level`.
struct ParamChange {
  std::string param;  // a key of the plant's `vehicle` parameters (c_f, v_x_kmh, f_s, ...)
  enum class Op { kScale, kSet } op = Op::kScale;
  double value = 1.0;
};

class EnvironmentEffect {
 public:
  virtual ~EnvironmentEffect() = default;
  virtual std::vector<ParamChange> changes() const = 0;
};

}  // namespace sbw
