#pragma once
// A component: declared input and output ports plus one step function.
// The executor owns time, wiring and transport; a component never reads a
// clock, never includes DDS headers and draws randomness only from the seed
// it is given.
//
// Ports are declared in the constructor and returned bound to the component,
// so a port's name is written once and a port cannot exist undeclared:
//   InputPort<msg::Measurement>& measurement_ = declare_input<msg::Measurement>("measurement", Delay::kSameStep);
//   OutputPort<msg::Actuation>& out_ = declare_output<msg::Actuation>("actuation");
// A port reads or writes the topic of its name unless the deployment remaps it.

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "runtime/run_results.h"
#include "runtime/topics.h"
#include "runtime/transport.h"

namespace sbw {

// Same-step inputs need the producer's sample of step k; delayed inputs take
// step k-1 (and a declared initial value at k = 0). Same-step edges must form
// a DAG.
enum class Delay { kSameStep, kDelayed };
// Real-time mode: a stale input keeps its newest sample, is replaced by its
// initial value, the fail-safe (zero torque, say), or makes the component skip
// the step. kSkipStep is for a component whose output states what the input
// was at this step (the sensor measuring the plant's state): published from
// an older sample, the output would be an old value stamped as new, which its
// consumers cannot tell from a fresh one. Skipped, nothing is published, and
// the consumers keep their last sample and know it missed this step.
enum class WhenStale { kKeepLast, kFailSafe, kSkipStep };
// An optional input without a producer in the deployment keeps its initial value.
enum class Wiring { kRequired, kOptional };

class InputPortBase {
 public:
  virtual ~InputPortBase() = default;
  InputPortBase(const InputPortBase&) = delete;
  InputPortBase& operator=(const InputPortBase&) = delete;

  const std::string& name() const { return name_; }
  const std::string& topic() const { return topic_; }
  void set_topic(std::string t) { topic_ = std::move(t); }
  const TopicType& type() const { return type_; }
  Delay delay() const { return delay_; }
  bool has_fail_safe() const { return stale_ == WhenStale::kFailSafe; }
  bool skips_step_when_stale() const { return stale_ == WhenStale::kSkipStep; }
  bool optional() const { return wiring_ == Wiring::kOptional; }

  // The current sample (type-erased; InputPort<T>::get() is the typed view).
  const void* current() const { return current_; }

  // Executor side.
  void bind(std::shared_ptr<Channel> channel) { channel_ = std::move(channel); }
  bool bound() const { return channel_ != nullptr; }
  Channel* channel() const { return channel_.get(); }
  // Makes the sample of producer step `step` current (step < 0: the initial
  // value). False if the transport has no such sample.
  bool fetch(int64_t step);
  // Real time: the sample of `step` if it arrives by `deadline`, else the
  // newest older one (hold); the step actually used (-1: none, initial value).
  int64_t fetch_newest(int64_t step, SteadyClock::time_point deadline);
  void use_initial() { current_ = initial_; }
  // Makes what a delivery chain (sensor and communication faults) delivered
  // current; nullptr: nothing delivered yet, the initial value.
  void deliver(const void* sample) { current_ = sample != nullptr ? sample : initial_; }
  bool has_received() const { return received_; }
  // Monotonic publication time of the current sample (real-time mode), 0 if unknown.
  int64_t current_publish_time_ns() const { return type_.header(current_).publish_time_ns(); }
  // Back to the state before step 0 (the initial value, nothing received).
  void reset() {
    current_ = initial_;
    received_ = false;
  }

 protected:
  InputPortBase(std::string name, const TopicType& type, Delay delay, WhenStale stale, Wiring wiring)
      : name_(name), topic_(std::move(name)), type_(type), delay_(delay), stale_(stale), wiring_(wiring) {}
  void set_initial(const void* initial) { initial_ = current_ = initial; }

 private:
  std::string name_;
  std::string topic_;
  const TopicType& type_;
  Delay delay_;
  WhenStale stale_;
  Wiring wiring_;
  const void* initial_ = nullptr;
  const void* current_ = nullptr;
  bool received_ = false;
  std::shared_ptr<Channel> channel_;
};

template <class T>
class InputPort final : public InputPortBase {
 public:
  const T& get() const { return *static_cast<const T*>(current()); }

 private:
  friend class Component;
  InputPort(std::string name, Delay delay, T initial, WhenStale stale, Wiring wiring)
      : InputPortBase(std::move(name), topic_type<T>(), delay, stale, wiring), initial_(std::move(initial)) {
    set_initial(&initial_);
  }
  T initial_;
};

// An input of a type known only at run time (the recorder's).
class AnyInputPort final : public InputPortBase {
 public:
  ~AnyInputPort() override { type().destroy(initial_); }

 private:
  friend class Component;
  AnyInputPort(std::string name, const TopicType& type, Delay delay)
      : InputPortBase(std::move(name), type, delay, WhenStale::kKeepLast, Wiring::kRequired), initial_(type.create()) {
    set_initial(initial_);
  }
  void* initial_;
};

class OutputPortBase {
 public:
  virtual ~OutputPortBase() = default;
  OutputPortBase(const OutputPortBase&) = delete;
  OutputPortBase& operator=(const OutputPortBase&) = delete;

  const std::string& name() const { return name_; }
  const std::string& topic() const { return topic_; }
  void set_topic(std::string t) { topic_ = std::move(t); }
  const TopicType& type() const { return type_; }

  // Executor side.
  void bind(std::shared_ptr<Channel> channel, uint64_t run_id, const std::string& producer, uint64_t deployment_hash);
  bool bound() const { return channel_ != nullptr; }
  // Stamps the header with `step` (and the publication time, real-time mode
  // only) and checks the payload: true if every field is finite.
  virtual bool stamp(int64_t step, int64_t publish_time_ns = 0) = 0;
  // The first payload field that is not finite ("" if none).
  std::string first_non_finite() { return type_.first_non_finite(sample_ptr()); }
  // Sends the stamped sample; false if it could not be sent (why_not() says why).
  virtual bool publish() = 0;
  std::string why_not() const;
  // Real-time overrun policies: replace this step's sample before publishing.
  virtual void restore_previous() = 0;  // hold the last published output
  virtual void set_fail_safe() = 0;     // all payload fields zero (e.g. zero torque)
  void set_keep_previous(bool on) { keep_previous_ = on; }
  // Back to the state before step 0 (a default sample).
  virtual void reset() = 0;

 protected:
  OutputPortBase(std::string name, const TopicType& type) : name_(name), topic_(std::move(name)), type_(type) {}
  virtual void* sample_ptr() = 0;
  Channel& channel() { return *channel_; }
  bool keep_previous_ = false;

 private:
  std::string name_;
  std::string topic_;
  const TopicType& type_;
  std::shared_ptr<Channel> channel_;
};

template <class T>
class OutputPort final : public OutputPortBase {
 public:
  T& sample() { return sample_; }
  const T& sample() const { return sample_; }
  void restore_previous() override {
    keep_header([this] { sample_ = previous_; });
  }
  void set_fail_safe() override {
    keep_header([this] { sample_ = T{}; });
  }
  void reset() override {
    keep_header([this] { sample_ = previous_ = T{}; });
  }
  // Typed: this runs for every output of every step.
  bool stamp(int64_t step, int64_t publish_time_ns) override {
    msg::SampleHeader& h = sample_.header();
    h.step(step);
    h.publish_time_ns(publish_time_ns);
    double probe = 0.0;  // v * 0 is 0 for finite v and NaN for inf or NaN
    TopicFields<T>::visit(sample_, [&probe](const char*, int, double v) { probe += v * 0.0; });
    return probe == 0.0;
  }
  bool publish() override {
    if (keep_previous_) previous_ = sample_;
    return channel().publish(&sample_);
  }

 private:
  friend class Component;
  explicit OutputPort(std::string name) : OutputPortBase(std::move(name), topic_type<T>()) {}
  void* sample_ptr() override { return &sample_; }
  template <class F>
  void keep_header(F&& f) {
    const msg::SampleHeader h = sample_.header();
    f();
    sample_.header() = h;
  }
  T sample_{};
  T previous_{};
};

// What a step may report. Anything but kOk ends a lockstep run cleanly at
// this step; its outputs are not published.
struct StepStatus {
  enum class Code { kOk, kDiverged, kFailed } code = Code::kOk;
  std::string message;
  static StepStatus ok() { return {}; }
  static StepStatus diverged(std::string m) { return {Code::kDiverged, std::move(m)}; }
  static StepStatus failed(std::string m) { return {Code::kFailed, std::move(m)}; }
  bool is_ok() const { return code == Code::kOk; }
};

struct StepContext {
  int64_t step = 0;        // k
  double time = 0;         // t_k = k * period, seconds
  double period = 0;       // this component's period (base period * every), seconds
  double base_period = 0;  // the deployment's period T: a sample of step j is (k - j) T old at step k
};

class Component {
 public:
  explicit Component(std::string name) : name_(std::move(name)) {}
  virtual ~Component() = default;
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  const std::string& name() const { return name_; }
  const std::vector<InputPortBase*>& inputs() const { return input_ptrs_; }
  const std::vector<OutputPortBase*>& outputs() const { return output_ptrs_; }

  virtual StepStatus step(const StepContext& ctx) = 0;
  // Back to the state before step 0, with the same parameters: a built graph
  // then runs again from k = 0 and gives the same bits as a fresh one.
  virtual void reset() = 0;
  // Before step 0 of every run (after reset() for a run again): open what it
  // writes - files, a server. Construction writes nothing: a deployment's
  // components are all built, and so checked, before its output directory
  // is touched. A failure (std::exception) fails the run before step 0.
  virtual void start() {}
  // Once after the last step (also after a failed run): flush files. A
  // failure (a file that could not be written) fails the run.
  virtual StepStatus finish() { return StepStatus::ok(); }
  // What this component adds to the run's results (summary.json).
  virtual void write_results(RunResults& results) const {}
  // A component with nothing to do in this run (a recorder without an output
  // directory) is not stepped: its inputs are not even fetched. Decided at
  // construction; only a component without outputs may be idle.
  virtual bool idle() const { return false; }

  // Called by the executor once the ports are wired: declaring another port
  // after that is a programming error.
  void seal() { sealed_ = true; }

 protected:
  template <class T>
  InputPort<T>& declare_input(const std::string& name, Delay delay, T initial = T{},
                              WhenStale stale = WhenStale::kKeepLast, Wiring wiring = Wiring::kRequired) {
    check_declarable(name);
    auto* port = new InputPort<T>(name, delay, std::move(initial), stale, wiring);
    inputs_.emplace_back(port);
    input_ptrs_.push_back(port);
    return *port;
  }
  InputPortBase& declare_input(const std::string& name, const TopicType& type, Delay delay);
  template <class T>
  OutputPort<T>& declare_output(const std::string& name) {
    check_declarable(name);
    auto* port = new OutputPort<T>(name);
    outputs_.emplace_back(port);
    output_ptrs_.push_back(port);
    return *port;
  }

 private:
  void check_declarable(const std::string& port) const;

  std::string name_;
  std::vector<std::unique_ptr<InputPortBase>> inputs_;
  std::vector<std::unique_ptr<OutputPortBase>> outputs_;
  std::vector<InputPortBase*> input_ptrs_;  // the same ports, for iteration in the step path
  std::vector<OutputPortBase*> output_ptrs_;
  bool sealed_ = false;
};

}  // namespace sbw
