#pragma once
// Inputs that brought no new sample this step, and what a consumer with
// `missed_inputs: predict` uses instead (docs/faults.md, "Missed samples").
//
// When nothing new has arrived for a consumer - a sample lost on the
// network, one late for a real-time deadline, a communication.drop or .stale
// fault, a producer that runs less often - the transport leaves it the
// sample it had, whose header step is the one seen at the previous step.
// Used as if current, a measurement a few periods old throws the section 5
// loop out of its funnel (the observer gain is 3600). One rule for the
// observer, the controller and the ADRC baseline:
//   - a missed measurement: the estimate now plus the innovation (y - estimate)
//     of the last step that had a new one - the old y moved along with the
//     estimate;
//   - a missed reference: carried forward along the derivatives it carries.
// A new sample is used as it is, however old (a constant delay is not
// predicted); whenever every sample arrives, predicting changes no bit.

#include <cstdint>
#include <limits>

#include "runtime/component.h"
#include "runtime/config.h"
#include "sbw/msg/sbw_topics.h"

namespace sbw {

// `missed_inputs:` of a consumer - predict a missed sample, or reuse it as if current.
enum class MissedInputs { kPredict, kReuse };
template <>
struct EnumNames<MissedInputs> {
  static constexpr std::pair<MissedInputs, const char*> values[] = {{MissedInputs::kPredict, "predict"},
                                                                    {MissedInputs::kReuse, "reuse"}};
};

// Whether an input brought a new sample: true at the first call and whenever
// `sample_step` differs from the previous call's (a new sample, even if an
// old one: a delayed delivery).
class NewSampleWatch {
 public:
  bool arrived(int64_t sample_step) {
    const bool is_new = sample_step != last_step_;
    last_step_ = sample_step;
    return is_new;
  }
  void reset() { last_step_ = kNone; }

 private:
  static constexpr int64_t kNone = std::numeric_limits<int64_t>::min();
  int64_t last_step_ = kNone;
};

// A measurement input, predicted while it is held.
class MissedMeasurement {
 public:
  explicit MissedMeasurement(bool predict) : predict_(predict) {}
  // This step's y: the sample's if it is new (or the consumer reuses), else
  // `estimate` plus the innovation remembered at the last new one.
  double y(const msg::Measurement& m, double estimate) {
    is_new_ = watch_.arrived(m.header().step());
    return (!is_new_ && predict_) ? estimate + innovation_ : m.y();
  }
  // y - estimate, as the consumer defines it; kept only at a step whose
  // measurement was new.
  void remember_innovation(double innovation) {
    if (is_new_) innovation_ = innovation;
  }
  void reset() {
    watch_.reset();
    innovation_ = 0.0;
  }

 private:
  bool predict_;
  NewSampleWatch watch_;
  bool is_new_ = true;
  double innovation_ = 0.0;
};

// A reference input, carried forward while it is held.
class MissedReference {
 public:
  explicit MissedReference(bool predict) : predict_(predict) {}
  // This step's reference: the received sample if it is new (or the consumer
  // reuses), else the received one `(k - its step) T` old, carried along its
  // own derivatives (second order; y_d'' and mu'' held: accurate to
  // O(age^3) for the smooth reference).
  const msg::Reference& at(const msg::Reference& received, const StepContext& ctx) {
    if (watch_.arrived(received.header().step()) || !predict_) return received;
    const double age = static_cast<double>(ctx.step - received.header().step()) * ctx.base_period;
    const double half_age2 = 0.5 * age * age;
    carried_ = received;
    carried_.y_d(received.y_d() + received.y_d_dot() * age + received.y_d_ddot() * half_age2);
    carried_.y_d_dot(received.y_d_dot() + received.y_d_ddot() * age);
    carried_.mu(received.mu() + received.mu_dot() * age + received.mu_ddot() * half_age2);
    carried_.mu_dot(received.mu_dot() + received.mu_ddot() * age);
    return carried_;
  }
  void reset() { watch_.reset(); }

 private:
  bool predict_;
  NewSampleWatch watch_;
  msg::Reference carried_;  // kept: no allocation per held step
};

}  // namespace sbw
