#pragma once
// Sensor faults (one field of a topic) and communication faults (a whole
// topic), where a sample is delivered to a consumer. `s` is the schedule's
// level, tau the time since the window began, n(k) the fault's own
// counter-based random numbers (the same for every consumer).
//
// Sensor, on field v of the sample of step k:
//   bias          v + s b
//   scale         v (1 + s (f - 1))
//   drift         v + s r tau
//   noise         v + s sigma n(k),  n ~ N(0, 1)               (a Gaussian noise burst)
//   freeze        the value of the last sample before the window (repeated)
//   spike         v + A with probability p per step (sign +-1 at random): outliers
//   quantization  q round(v / q)
// Communication, on the whole sample of step k:
//   drop          lost with probability p (default 1): the consumer keeps the last sample it got
//   delay         the sample of step k - n instead (the oldest one kept, early in the run)
//   duplicate     the sample arrives twice; a receiver that takes each step once discards
//                 the copy (what DDS readers here do): delivered unchanged, the copies counted
//   stale         the sample of step (onset - age), repeated for the whole window
//   corrupt       one field set to NaN or one bit of it flipped; a sample that is then not
//                 finite is rejected and counted, as every receiver here does (the consumer
//                 keeps the last sample it got); a flipped bit that stays finite goes through
//   reorder       within the window every other sample arrives after the next one: at
//                 steps onset, onset + 2, ... the consumer still has the previous sample

#include <deque>
#include <string>

#include "runtime/config.h"
#include "runtime/faults.h"

namespace sbw::faults {

// A fault that changes one field of the sample (the sensor kinds).
class FieldFault : public SampleManipulator {
 public:
  // `sees_healthy`: the kind wants the values outside its windows and keeps
  // state of its own (freeze); the others are pure functions of (value, step)
  // and share their last result between the consumers of one process.
  explicit FieldFault(const DeliveryContext& c, bool sees_healthy = false);
  ~FieldFault() override;
  const void* deliver(const void* produced, int64_t step) final;
  bool may_lose() const override { return false; }
  void reset() override { clear_events(); }

 protected:
  // The faulty value of field value v of the sample of `step`, at `level`.
  virtual double change(double v, int64_t step, double level) = 0;
  // Sees every value delivered unchanged (outside the windows).
  virtual void healthy(double v) {}
  const DeliveryContext& context() const { return c_; }
  double since_onset(int64_t step) const;

 private:
  DeliveryContext c_;
  bool sees_healthy_;
  std::ptrdiff_t offset_;  // of the field in a sample, -1: not a double (through value/set_value)
  void* copy_;
};

class SensorBias final : public FieldFault {
 public:
  struct Params {
    double bias = 0;
    template <class V>
    void visit(V& v) {
      v("bias", bias);
    }
  };
  SensorBias(const Params& p, const DeliveryContext& c) : FieldFault(c), p_(p) {}

 private:
  double change(double v, int64_t, double level) override { return v + level * p_.bias; }
  Params p_;
};

class SensorScale final : public FieldFault {
 public:
  struct Params {
    double factor = 1;
    template <class V>
    void visit(V& v) {
      v("factor", factor);
    }
  };
  SensorScale(const Params& p, const DeliveryContext& c) : FieldFault(c), p_(p) {}

 private:
  double change(double v, int64_t, double level) override;
  Params p_;
};

class SensorDrift final : public FieldFault {
 public:
  struct Params {
    double rate = 0;  // [unit of the field / s]
    template <class V>
    void visit(V& v) {
      v("rate", rate);
    }
  };
  SensorDrift(const Params& p, const DeliveryContext& c) : FieldFault(c), p_(p) {}

 private:
  double change(double v, int64_t step, double level) override { return v + level * p_.rate * since_onset(step); }
  Params p_;
};

class SensorNoise final : public FieldFault {
 public:
  struct Params {
    double std = 0;
    template <class V>
    void visit(V& v) {
      v("std", std, non_negative());
    }
  };
  SensorNoise(const Params& p, const DeliveryContext& c) : FieldFault(c), p_(p) {}

 private:
  double change(double v, int64_t step, double level) override;
  Params p_;
};

class SensorFreeze final : public FieldFault {
 public:
  struct Params {
    template <class V>
    void visit(V&) {}
  };
  SensorFreeze(const Params&, const DeliveryContext& c) : FieldFault(c, true) {}
  void reset() override {
    FieldFault::reset();
    have_ = false;
  }

 private:
  double change(double v, int64_t, double) override;
  void healthy(double v) override {
    last_ = v;
    have_ = true;
  }
  double last_ = 0;
  bool have_ = false;
};

class SensorSpike final : public FieldFault {
 public:
  struct Params {
    double amplitude = 0;
    double probability = 0.01;
    template <class V>
    void visit(V& v) {
      v("amplitude", amplitude);
      v("probability", probability, between(0.0, 1.0));
    }
  };
  SensorSpike(const Params& p, const DeliveryContext& c) : FieldFault(c), p_(p) {}

 private:
  double change(double v, int64_t step, double level) override;
  Params p_;
};

class SensorQuantization final : public FieldFault {
 public:
  struct Params {
    double resolution = 0;
    template <class V>
    void visit(V& v) {
      v("resolution", resolution, positive());
    }
  };
  SensorQuantization(const Params& p, const DeliveryContext& c) : FieldFault(c), p_(p) {}

 private:
  double change(double v, int64_t, double) override;
  Params p_;
};

// --- communication ----------------------------------------------------------------

class CommunicationDrop final : public SampleManipulator {
 public:
  struct Params {
    double probability = 1.0;
    template <class V>
    void visit(V& v) {
      v("probability", probability, between(0.0, 1.0));
    }
  };
  CommunicationDrop(const Params& p, const DeliveryContext& c) : p_(p), c_(c) {}
  const void* deliver(const void* produced, int64_t step) override;
  void reset() override { clear_events(); }

 private:
  Params p_;
  DeliveryContext c_;
};

// Keeps copies of the last samples it saw, by step.
class SampleHistory {
 public:
  SampleHistory(const TopicType& type, std::size_t depth) : type_(type), depth_(depth) {}
  ~SampleHistory();
  void push(const void* sample, int64_t step);
  // The sample of `step` if kept, else the oldest kept one (nullptr if none).
  const void* at_or_oldest(int64_t step) const;
  void clear();

 private:
  const TopicType& type_;
  std::size_t depth_;
  std::deque<std::pair<int64_t, void*>> kept_;  // oldest first
  std::deque<void*> spare_;
};

class CommunicationDelay final : public SampleManipulator {
 public:
  struct Params {
    int64_t steps = 1;
    template <class V>
    void visit(V& v) {
      v("steps", steps, at_least(1));
    }
  };
  CommunicationDelay(const Params& p, const DeliveryContext& c)
      : p_(p), c_(c), history_(*c.type, static_cast<std::size_t>(p.steps) + 1) {}
  const void* deliver(const void* produced, int64_t step) override;
  bool may_lose() const override { return false; }
  void reset() override {
    clear_events();
    history_.clear();
  }

 private:
  Params p_;
  DeliveryContext c_;
  SampleHistory history_;
};

class CommunicationDuplicate final : public SampleManipulator {
 public:
  struct Params {
    template <class V>
    void visit(V&) {}
  };
  CommunicationDuplicate(const Params&, const DeliveryContext& c) : c_(c) {}
  const void* deliver(const void* produced, int64_t step) override;
  bool may_lose() const override { return false; }
  void reset() override { clear_events(); }

 private:
  DeliveryContext c_;
};

class CommunicationStale final : public SampleManipulator {
 public:
  struct Params {
    int64_t age = 0;  // steps before the onset
    template <class V>
    void visit(V& v) {
      v("age", age, at_least(0));
    }
  };
  CommunicationStale(const Params& p, const DeliveryContext& c);
  ~CommunicationStale() override;
  const void* deliver(const void* produced, int64_t step) override;
  bool may_lose() const override { return false; }
  void reset() override;

 private:
  Params p_;
  DeliveryContext c_;
  SampleHistory history_;
  void* stale_;
  int64_t window_ = -1;  // onset of the window the stale sample belongs to
};

class CommunicationCorrupt final : public SampleManipulator {
 public:
  struct Params {
    std::string field;  // a field of the topic (x_hat_1, u_m, ...)
    enum class Mode { kNan, kBitflip } mode = Mode::kNan;
    int64_t bit = 62;  // bitflip: which bit of the IEEE 754 double (0 = least significant)
    template <class V>
    void visit(V& v) {
      v("field", field);
      v("mode", mode);
      v("bit", bit, at_least(0));
    }
    void validate(const ConfigLocation& where) const;
  };
  CommunicationCorrupt(const Params& p, const DeliveryContext& c);
  ~CommunicationCorrupt() override;
  const void* deliver(const void* produced, int64_t step) override;
  void reset() override { clear_events(); }

 private:
  Params p_;
  DeliveryContext c_;
  int field_;
  void* copy_;
};

class CommunicationReorder final : public SampleManipulator {
 public:
  struct Params {
    template <class V>
    void visit(V&) {}
  };
  CommunicationReorder(const Params&, const DeliveryContext& c) : c_(c) {}
  const void* deliver(const void* produced, int64_t step) override;
  void reset() override { clear_events(); }

 private:
  DeliveryContext c_;
};

}  // namespace sbw::faults

template <>
struct sbw::EnumNames<sbw::faults::CommunicationCorrupt::Params::Mode> {
  using M = sbw::faults::CommunicationCorrupt::Params::Mode;
  static constexpr std::pair<M, const char*> values[] = {{M::kNan, "nan"}, {M::kBitflip, "bitflip"}};
};
