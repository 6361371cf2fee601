#pragma once
// A component: declared input and output ports plus one step function.
// The executor owns time, wiring and transport; a component never reads a
// clock, never includes DDS headers and draws randomness only from the seed
// it is given.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "runtime/transport.h"

namespace sbw {


// Same-step inputs need the producer's sample of step k; delayed inputs take
// step k-1 (and a declared initial value at k = 0). Same-step edges must form
// a DAG.
enum class Delay { kSameStep, kDelayed };

class InputPortBase {
 public:
  InputPortBase(std::string name, TopicKind kind, Delay delay, bool fail_safe)
      : name_(std::move(name)), kind_(kind), delay_(delay), fail_safe_(fail_safe) {}
  virtual ~InputPortBase() = default;
  const std::string& name() const { return name_; }
  const std::string& topic() const { return topic_; }
  void set_topic(std::string t) { topic_ = std::move(t); }
  TopicKind kind() const { return kind_; }
  Delay delay() const { return delay_; }
  // Real-time mode: a stale input with a fail-safe is replaced by the initial
  // value; one without keeps its newest sample (hold).
  bool has_fail_safe() const { return fail_safe_; }
  virtual void bind(const std::shared_ptr<ChannelBase>& channel) = 0;
  // Makes the sample of producer step `step` current (step < 0: the initial
  // value). Returns false if the transport has no such sample.
  virtual bool fetch(int64_t step) = 0;
  // Real-time: the sample of `step` if it arrives by `deadline`, else the
  // newest older one (hold); the step actually used (-1: none, initial value).
  virtual int64_t fetch_newest(int64_t step, std::chrono::steady_clock::time_point deadline) = 0;
  // Uses the declared initial value (the fail-safe input) for this step.
  virtual void use_initial() = 0;
  // Whether a sample ever arrived on this input (real-time mode).
  virtual bool has_received() const = 0;
  // Monotonic publication time of the current sample (real-time mode), 0 if unknown.
  virtual int64_t current_publish_time_ns() const = 0;

 private:
  std::string name_;
  std::string topic_;
  TopicKind kind_;
  Delay delay_;
  bool fail_safe_;
};

template <class T>
class InputPort final : public InputPortBase {
 public:
  enum FailSafe { kHoldWhenStale, kFailSafeWhenStale };
  InputPort(std::string name, Delay delay, T initial = T{}, FailSafe stale = kHoldWhenStale)
      : InputPortBase(std::move(name), TopicTraits<T>::kind, delay, stale == kFailSafeWhenStale),
        initial_(std::move(initial)) {}
  const T& get() const { return *current_; }
  void bind(const std::shared_ptr<ChannelBase>& channel) override {
    channel_ = std::static_pointer_cast<Channel<T>>(channel);
  }
  bool fetch(int64_t step) override {
    if (step < 0) {
      current_ = &initial_;
      return true;
    }
    const T* s = channel_->read(step);
    if (s == nullptr) return false;
    current_ = s;
    return true;
  }
  int64_t fetch_newest(int64_t step, std::chrono::steady_clock::time_point deadline) override {
    if (step < 0) {
      current_ = &initial_;
      return -1;
    }
    const T* s = channel_->read_newest(step, deadline);
    if (s == nullptr) {
      current_ = &initial_;
      return -1;
    }
    current_ = s;
    received_ = true;
    return s->header().step();
  }
  void use_initial() override { current_ = &initial_; }
  bool has_received() const override { return received_; }
  int64_t current_publish_time_ns() const override { return current_->header().publish_time_ns(); }

 private:
  T initial_;
  const T* current_ = &initial_;
  bool received_ = false;
  std::shared_ptr<Channel<T>> channel_;
};

class OutputPortBase {
 public:
  OutputPortBase(std::string name, TopicKind kind) : name_(std::move(name)), kind_(kind) {}
  virtual ~OutputPortBase() = default;
  const std::string& name() const { return name_; }
  const std::string& topic() const { return topic_; }
  void set_topic(std::string t) { topic_ = std::move(t); }
  TopicKind kind() const { return kind_; }
  virtual void bind(const std::shared_ptr<ChannelBase>& channel, uint64_t run_id, const std::string& producer,
                    uint64_t deployment_hash) = 0;
  // Stamps the header with `step` (and the publication time, real-time mode
  // only) and checks the payload: "" if every field is finite, else the name
  // of the first bad field.
  virtual std::string stamp(int64_t step, int64_t publish_time_ns = 0) = 0;
  // "" if sent, else why not.
  virtual std::string publish() = 0;
  // Real-time overrun policies: replace this step's sample before publishing.
  virtual void restore_previous() = 0;   // hold the last published output
  virtual void set_fail_safe() = 0;      // all payload fields zero (e.g. zero torque)
  virtual void set_keep_previous(bool on) = 0;  // real-time mode keeps the last output for "hold"

 private:
  std::string name_;
  std::string topic_;
  TopicKind kind_;
};

template <class T>
class OutputPort final : public OutputPortBase {
 public:
  explicit OutputPort(std::string name) : OutputPortBase(std::move(name), TopicTraits<T>::kind) {}
  T& sample() { return sample_; }
  const T& sample() const { return sample_; }
  void bind(const std::shared_ptr<ChannelBase>& channel, uint64_t run_id, const std::string& producer,
            uint64_t deployment_hash) override {
    channel_ = std::static_pointer_cast<Channel<T>>(channel);
    auto& h = sample_.header();
    h.run_id(run_id);
    h.producer(producer);
    h.deployment_hash(deployment_hash);
  }
  std::string stamp(int64_t step, int64_t publish_time_ns) override {
    sample_.header().step(step);
    sample_.header().publish_time_ns(publish_time_ns);
    return first_non_finite_field(sample_);
  }
  std::string publish() override {
    if (keep_previous_) previous_ = sample_;
    if (channel_->publish(sample_)) return {};
    const std::string why = channel_->failure();
    return why.empty() ? std::string("publish failed") : why;
  }
  void restore_previous() override {
    const msg::SampleHeader h = sample_.header();
    sample_ = previous_;
    sample_.header() = h;
  }
  void set_fail_safe() override {
    const msg::SampleHeader h = sample_.header();
    sample_ = T{};
    sample_.header() = h;
  }
  void set_keep_previous(bool on) override { keep_previous_ = on; }

 private:
  T sample_{};
  T previous_{};
  bool keep_previous_ = false;
  std::shared_ptr<Channel<T>> channel_;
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
  int64_t step = 0;       // k
  double time = 0;        // t_k = k * period, seconds
  double period = 0;      // this component's period (base period * every), seconds
};

class Component {
 public:
  explicit Component(std::string name) : name_(std::move(name)) {}
  virtual ~Component() = default;
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  const std::string& name() const { return name_; }
  const std::vector<InputPortBase*>& inputs() const { return inputs_; }
  const std::vector<OutputPortBase*>& outputs() const { return outputs_; }

  virtual StepStatus step(const StepContext& ctx) = 0;
  // Called once after the last step (also after a failed run): flush files.
  virtual void finish() {}

 protected:
  // Ports live as members of the derived class; register them in its constructor.
  void declare(InputPortBase& port, const std::string& default_topic) {
    port.set_topic(default_topic);
    inputs_.push_back(&port);
  }
  void declare(OutputPortBase& port, const std::string& default_topic) {
    port.set_topic(default_topic);
    outputs_.push_back(&port);
  }

 private:
  std::string name_;
  std::vector<InputPortBase*> inputs_;
  std::vector<OutputPortBase*> outputs_;
};

}  // namespace sbw
