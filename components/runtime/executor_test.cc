// The lockstep executor: ordering, same-step cycles, wiring errors, delayed
// edges with initial values, multi-rate hold.
#include "runtime/executor.h"

#include <gtest/gtest.h>

#include <set>
#include <thread>

#include "runtime/config.h"
#include "runtime/local_transport.h"

namespace sbw {
namespace {

// y_out(k) = y_in (same-step or delayed) + 1; a source if it has no input.
class Adder final : public Component {
 public:
  Adder(std::string name, const std::string& in_topic, Delay delay, const std::string& out_topic, double initial = 0)
      : Component(std::move(name)) {
    if (!in_topic.empty()) {
      in_ = &declare_input<msg::Measurement>("in", delay, make(initial));
      in_->set_topic(in_topic);
    }
    out_.set_topic(out_topic);
  }
  StepStatus step(const StepContext& ctx) override {
    out_.sample().y((in_ != nullptr ? in_->get().y() : 100.0 * static_cast<double>(ctx.step)) + 1.0);
    seen_.push_back(out_.sample().y());
    return StepStatus::ok();
  }
  void reset() override { seen_.clear(); }
  static msg::Measurement make(double y) {
    msg::Measurement m;
    m.y(y);
    return m;
  }
  std::vector<double> seen_;

 private:
  InputPort<msg::Measurement>* in_ = nullptr;
  OutputPort<msg::Measurement>& out_ = declare_output<msg::Measurement>("out");
};

std::vector<ScheduledComponent> chain(std::vector<std::unique_ptr<Component>> cs, std::vector<int64_t> every = {}) {
  std::vector<ScheduledComponent> out;
  for (std::size_t i = 0; i < cs.size(); ++i) out.push_back({std::move(cs[i]), every.empty() ? 1 : every[i]});
  return out;
}

TEST(Executor, OrdersSameStepProducersFirstWhateverTheDeclarationOrder) {
  std::vector<std::unique_ptr<Component>> cs;
  cs.push_back(std::make_unique<Adder>("c", "b_out", Delay::kSameStep, "c_out"));
  cs.push_back(std::make_unique<Adder>("b", "a_out", Delay::kSameStep, "b_out"));
  cs.push_back(std::make_unique<Adder>("a", "", Delay::kSameStep, "a_out"));
  LocalTransport t;
  Executor ex(chain(std::move(cs)), t, {});
  EXPECT_EQ(ex.order(), (std::vector<std::string>{"a", "b", "c"}));
  ASSERT_TRUE(ex.run(3).completed());
  EXPECT_EQ(static_cast<Adder*>(ex.find("c"))->seen_, (std::vector<double>{3, 103, 203}));
}

TEST(Executor, SameStepCycleIsRejectedWithTheNamesOnIt) {
  std::vector<std::unique_ptr<Component>> cs;
  cs.push_back(std::make_unique<Adder>("source", "", Delay::kSameStep, "s_out"));
  cs.push_back(std::make_unique<Adder>("observer", "controller_out", Delay::kSameStep, "observer_out"));
  cs.push_back(std::make_unique<Adder>("controller", "observer_out", Delay::kSameStep, "controller_out"));
  LocalTransport t;
  try {
    Executor ex(chain(std::move(cs)), t, {});
    FAIL() << "expected a cycle error";
  } catch (const ConfigError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("same-step cycle"), std::string::npos) << m;
    EXPECT_TRUE(m.find("observer -> controller -> observer") != std::string::npos ||
                m.find("controller -> observer -> controller") != std::string::npos)
        << m;
    EXPECT_EQ(m.find("source"), std::string::npos) << "only the names on the cycle: " << m;
  }
}

TEST(Executor, DelayedEdgeBreaksTheCycleAndUsesTheInitialValue) {
  std::vector<std::unique_ptr<Component>> cs;
  cs.push_back(std::make_unique<Adder>("observer", "controller_out", Delay::kDelayed, "observer_out", 10.0));
  cs.push_back(std::make_unique<Adder>("controller", "observer_out", Delay::kSameStep, "controller_out"));
  LocalTransport t;
  Executor ex(chain(std::move(cs)), t, {});
  ASSERT_TRUE(ex.run(3).completed());
  // k=0: observer = 10 + 1 = 11, controller = 12; k=1: observer = 12 + 1 = 13, controller 14 ...
  EXPECT_EQ(static_cast<Adder*>(ex.find("observer"))->seen_, (std::vector<double>{11, 13, 15}));
  EXPECT_EQ(static_cast<Adder*>(ex.find("controller"))->seen_, (std::vector<double>{12, 14, 16}));
}

TEST(Executor, SlowerProducerIsHeldBetweenReleases) {
  std::vector<std::unique_ptr<Component>> cs;
  cs.push_back(std::make_unique<Adder>("slow", "", Delay::kSameStep, "slow_out"));
  cs.push_back(std::make_unique<Adder>("fast", "slow_out", Delay::kSameStep, "fast_out"));
  cs.push_back(std::make_unique<Adder>("fast_delayed", "slow_out", Delay::kDelayed, "fd_out", -1.0));
  LocalTransport t;
  Executor ex(chain(std::move(cs), {3, 1, 1}), t, {});
  ASSERT_TRUE(ex.run(7).completed());
  EXPECT_EQ(static_cast<Adder*>(ex.find("slow"))->seen_, (std::vector<double>{1, 301, 601}));
  EXPECT_EQ(static_cast<Adder*>(ex.find("fast"))->seen_, (std::vector<double>{2, 2, 2, 302, 302, 302, 602}));
  EXPECT_EQ(static_cast<Adder*>(ex.find("fast_delayed"))->seen_, (std::vector<double>{0, 2, 2, 2, 302, 302, 302}));
}

TEST(Executor, MissingProducerNamesTheInputAndTopic) {
  std::vector<std::unique_ptr<Component>> cs;
  cs.push_back(std::make_unique<Adder>("lonely", "nobody_publishes_this", Delay::kSameStep, "x"));
  LocalTransport t;
  try {
    Executor ex(chain(std::move(cs)), t, {});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "input 'in' of component 'lonely' reads topic 'nobody_publishes_this', which no component publishes");
  }
}

TEST(Executor, DuplicateProducerIsRejected) {
  std::vector<std::unique_ptr<Component>> cs;
  cs.push_back(std::make_unique<Adder>("a", "", Delay::kSameStep, "same"));
  cs.push_back(std::make_unique<Adder>("b", "", Delay::kSameStep, "same"));
  LocalTransport t;
  EXPECT_THROW(Executor(chain(std::move(cs)), t, {}), ConfigError);
}

class NaNSource final : public Component {
 public:
  NaNSource() : Component("nan_source") { out_.set_topic("n"); }
  StepStatus step(const StepContext& ctx) override {
    out_.sample().y(ctx.step == 2 ? std::nan("") : 1.0);
    return StepStatus::ok();
  }
  void reset() override {}
  OutputPort<msg::Measurement>& out_ = declare_output<msg::Measurement>("out");
};

TEST(Executor, NonFiniteOutputStopsTheRunBeforeItIsPublished) {
  std::vector<std::unique_ptr<Component>> cs;
  cs.push_back(std::make_unique<NaNSource>());
  cs.push_back(std::make_unique<Adder>("sink", "n", Delay::kSameStep, "s"));
  LocalTransport t;
  Executor ex(chain(std::move(cs)), t, {});
  const RunOutcome o = ex.run(10);
  EXPECT_EQ(o.code, RunOutcome::Code::kDiverged);
  EXPECT_EQ(o.steps_completed, 2);
  EXPECT_EQ(o.component, "nan_source");
  EXPECT_NE(o.message.find("field 'y' is not finite"), std::string::npos) << o.message;
  EXPECT_EQ(static_cast<Adder*>(ex.find("sink"))->seen_.size(), 2u) << "the sink never saw the NaN";
}

// A transport where one topic comes from a fake remote channel and every
// other topic is local.
class OneRemoteTopicTransport final : public Transport {
 public:
  OneRemoteTopicTransport(std::string topic, std::shared_ptr<Channel> remote)
      : topic_(std::move(topic)), remote_(std::move(remote)) {}
  std::string name() const override { return "one-remote-topic"; }
  std::shared_ptr<Channel> open_channel(const std::string& topic, const TopicType& type) override {
    return topic == topic_ ? remote_ : local_.open_channel(topic, type);
  }
  void sleep_until(SteadyClock::time_point t) override {
    ++sleeps;
    Transport::sleep_until(t);
  }
  int64_t sleeps = 0;  // the loop's sleeps until a release

 private:
  std::string topic_;
  std::shared_ptr<Channel> remote_;
  LocalTransport local_;
};

// A remote measurement whose first samples never arrive (a peer that starts
// late): nothing for steps < first_step, then every step on time.
class FirstStepsMissingChannel final : public Channel {
 public:
  explicit FirstStepsMissingChannel(int64_t first_step) : first_step_(first_step) {}
  const TopicType& type() const override { return topic_type<msg::Measurement>(); }
  bool publish(const void*) override { return false; }
  const void* read(int64_t step) override { return read_newest(step, {}); }
  const void* read_newest(int64_t step, std::chrono::steady_clock::time_point) override {
    if (step < first_step_) return nullptr;
    sample_.header().step(step);
    sample_.y(0.5);
    return &sample_;
  }

 private:
  int64_t first_step_;
  msg::Measurement sample_;
};

// out = measurement (same step, remote) + command (delayed) + 1.
class TwoInputObserver final : public Component {
 public:
  TwoInputObserver() : Component("observer") {
    command_.set_topic("controller_out");
    out_.set_topic("observer_out");
  }
  StepStatus step(const StepContext&) override {
    out_.sample().y(measurement_.get().y() + command_.get().y() + 1.0);
    ++steps_run_;
    return StepStatus::ok();
  }
  void reset() override { steps_run_ = 0; }
  int steps_run_ = 0;

 private:
  InputPort<msg::Measurement>& measurement_ = declare_input<msg::Measurement>("measurement", Delay::kSameStep);
  InputPort<msg::Measurement>& command_ = declare_input<msg::Measurement>("command", Delay::kDelayed);
  OutputPort<msg::Measurement>& out_ = declare_output<msg::Measurement>("out");
};

TEST(ExecutorRealtime, AMissedFirstStepDoesNotDeadlockALoopClosedByADelayedEdge) {
  // observer <- measurement (remote, first sample at step 3), command (delayed, from the controller);
  // controller <- estimate (same step). The controller's command has never been published when the
  // observer first gets a measurement: the delayed edge must give its initial value, not block.
  std::vector<std::unique_ptr<Component>> cs;
  cs.push_back(std::make_unique<TwoInputObserver>());
  cs.push_back(std::make_unique<Adder>("controller", "observer_out", Delay::kSameStep, "controller_out"));
  OneRemoteTopicTransport t("measurement", std::make_shared<FirstStepsMissingChannel>(3));
  Executor ex(chain(std::move(cs)), t, {}, {{"measurement", RemoteProducer{"sensor", 1}}});
  std::map<std::string, ComponentTiming> timing;
  RealtimeOptions options;
  options.start = std::chrono::steady_clock::now();
  ASSERT_TRUE(ex.run_realtime(10, options, timing).completed());
  EXPECT_EQ(static_cast<TwoInputObserver*>(ex.find("observer"))->steps_run_, 7) << "steps 3..9";
  // k = 3: observer = 0.5 + 0 (initial command) + 1, controller = 2.5; k = 4: observer = 0.5 + 2.5 + 1 ...
  const std::vector<double>& controller = static_cast<Adder*>(ex.find("controller"))->seen_;
  ASSERT_EQ(controller.size(), 7u);
  EXPECT_EQ(controller[0], 2.5);
  EXPECT_EQ(controller[1], 5.0);
  EXPECT_EQ(timing["observer"].deadline_misses, 4) << "3 steps without a measurement, 1 without a command";
}

// realtime.wake: a process whose first component waits for another
// process's sample of the step anyway goes straight to that wait (input, the
// default); with wake: release, a release offset, or only a delayed input
// (the plant: nothing else would pace it) it sleeps until each release.
TEST(ExecutorRealtime, AProcessWokenByItsFirstInputDoesNotSleepUntilItsReleases) {
  auto sleeps = [](Delay delay, RealtimePolicy policy) {
    std::vector<std::unique_ptr<Component>> cs;
    cs.push_back(std::make_unique<Adder>("sensor", "state", delay, "measurement"));
    cs.push_back(std::make_unique<Adder>("observer", "measurement", Delay::kSameStep, "estimate"));
    RealtimeOptions options;
    options.start = SteadyClock::now();
    options.policies["sensor"] = policy;
    OneRemoteTopicTransport t("state", std::make_shared<FirstStepsMissingChannel>(0));
    Executor ex(chain(std::move(cs)), t, {0, 0, 1'000'000}, {{"state", RemoteProducer{"plant", 1}}});
    std::map<std::string, ComponentTiming> timing;
    EXPECT_TRUE(ex.run_realtime(10, options, timing).completed());
    EXPECT_EQ(static_cast<Adder*>(ex.find("observer"))->seen_.size(), 10u);
    return t.sleeps;
  };
  RealtimePolicy by_input, by_release, offset;
  by_release.wake = RealtimePolicy::Wake::kRelease;
  offset.offset_us = 100;
  EXPECT_EQ(sleeps(Delay::kSameStep, by_input), 0) << "the wait for the state paces each step";
  EXPECT_EQ(sleeps(Delay::kSameStep, by_release), 10);
  EXPECT_EQ(sleeps(Delay::kSameStep, offset), 10) << "an offset asks for the release";
  EXPECT_EQ(sleeps(Delay::kDelayed, by_input), 10) << "a delayed input does not wait: the release paces the step";
}

// out = the sum of its inputs (same step) + 1, or 100 k + 1 without inputs;
// writes its name to `log` at each step.
class LoggingSum final : public Component {
 public:
  LoggingSum(std::string name, const std::vector<std::string>& in_topics, const std::string& out_topic,
             std::vector<std::string>* log)
      : Component(std::move(name)), log_(log) {
    for (std::size_t i = 0; i < in_topics.size(); ++i) {
      ins_.push_back(&declare_input<msg::Measurement>("in" + std::to_string(i), Delay::kSameStep));
      ins_.back()->set_topic(in_topics[i]);
    }
    out_.set_topic(out_topic);
  }
  StepStatus step(const StepContext& ctx) override {
    double y = ins_.empty() ? 100.0 * static_cast<double>(ctx.step) : 0.0;
    for (InputPort<msg::Measurement>* in : ins_) y += in->get().y();
    out_.sample().y(y + 1.0);
    seen_.push_back(y + 1.0);
    log_->push_back(name());
    return StepStatus::ok();
  }
  void reset() override { seen_.clear(); }
  std::vector<double> seen_;

 private:
  std::vector<std::string>* log_;
  std::vector<InputPort<msg::Measurement>*> ins_;
  OutputPort<msg::Measurement>& out_ = declare_output<msg::Measurement>("out");
};

// The ECU of paper-hil.yaml: reference (no inputs), observer (waits for the
// remote measurement), controller (both). In real time the observer steps
// first, so the process is woken by the measurement rather than at each
// release for the reference - unless the observer reads the reference, or
// another process does (it could be the measurement's own producer).
TEST(ExecutorRealtime, AComponentThatWaitsForAnotherProcessStepsFirstWhenThoseAheadOfItAllow) {
  struct Result {
    int64_t sleeps = 0;
    std::vector<std::string> step_0;
    std::vector<double> controller;
  };
  auto run = [](bool observer_reads_reference, const std::set<std::string>& read_elsewhere) {
    std::vector<std::string> log;
    std::vector<std::unique_ptr<Component>> cs;
    cs.push_back(std::make_unique<LoggingSum>("reference", std::vector<std::string>{}, "y_d", &log));
    cs.push_back(std::make_unique<LoggingSum>(
        "observer",
        observer_reads_reference ? std::vector<std::string>{"state", "y_d"} : std::vector<std::string>{"state"},
        "estimate", &log));
    cs.push_back(std::make_unique<LoggingSum>("controller", std::vector<std::string>{"y_d", "estimate"}, "u", &log));
    OneRemoteTopicTransport t("state", std::make_shared<FirstStepsMissingChannel>(0));
    Executor ex(chain(std::move(cs)), t, {0, 0, 1'000'000}, {{"state", RemoteProducer{"rig", 1}}});
    EXPECT_EQ(ex.order(), (std::vector<std::string>{"reference", "observer", "controller"})) << "execution order";
    RealtimeOptions options;
    options.start = SteadyClock::now();
    options.topics_read_elsewhere = read_elsewhere;
    std::map<std::string, ComponentTiming> timing;
    EXPECT_TRUE(ex.run_realtime(10, options, timing).completed());
    EXPECT_EQ(timing["controller"].deadline_misses, 0);
    Result r;
    r.sleeps = t.sleeps;
    r.step_0.assign(log.begin(), log.begin() + std::min<std::ptrdiff_t>(3, static_cast<std::ptrdiff_t>(log.size())));
    r.controller = static_cast<LoggingSum*>(ex.find("controller"))->seen_;
    return r;
  };
  const Result moved = run(false, {});
  EXPECT_EQ(moved.sleeps, 0) << "woken by the measurement";
  EXPECT_EQ(moved.step_0, (std::vector<std::string>{"observer", "reference", "controller"}));
  ASSERT_EQ(moved.controller.size(), 10u);
  for (std::size_t k = 0; k < 10; ++k)  // y_d + estimate + 1 = (100 k + 1) + (0.5 + 1) + 1
    EXPECT_EQ(moved.controller[k], 100.0 * static_cast<double>(k) + 3.5) << "step " << k;

  const Result read_by_another_process = run(false, {"y_d"});
  EXPECT_EQ(read_by_another_process.sleeps, 10);
  EXPECT_EQ(read_by_another_process.step_0, (std::vector<std::string>{"reference", "observer", "controller"}));
  EXPECT_EQ(read_by_another_process.controller, moved.controller) << "the same values in either order";

  const Result dependent = run(true, {});
  EXPECT_EQ(dependent.sleeps, 10) << "the observer needs the reference's step first";
  EXPECT_EQ(dependent.step_0, (std::vector<std::string>{"reference", "observer", "controller"}));
}

// A remote topic whose sample of step j arrives `lateness` after the release
// of step j + 1 - the delayed input of the consumer at that step, a little
// late, as the plant's torque is when the chain runs long. Its y is j.
class LateByChannel final : public Channel {
 public:
  LateByChannel(SteadyClock::time_point start, std::chrono::nanoseconds period, std::chrono::nanoseconds lateness)
      : start_(start), period_(period), lateness_(lateness) {}
  const TopicType& type() const override { return topic_type<msg::Measurement>(); }
  bool publish(const void*) override { return false; }
  const void* read(int64_t step) override { return read_newest(step, SteadyClock::time_point::max()); }
  const void* read_newest(int64_t step, SteadyClock::time_point deadline) override {
    if (arrival(step) <= deadline) std::this_thread::sleep_until(arrival(step));  // it comes in time
    const auto now = SteadyClock::now();
    int64_t newest = step;
    while (newest >= 0 && arrival(newest) > now) --newest;
    if (newest < 0) return nullptr;
    sample_.header().step(newest);
    // Published as it arrives (the clock of the real-time input ages).
    sample_.header().publish_time_ns(
        std::chrono::duration_cast<std::chrono::nanoseconds>(arrival(newest).time_since_epoch()).count());
    sample_.y(static_cast<double>(newest));
    return &sample_;
  }

 private:
  SteadyClock::time_point arrival(int64_t j) const { return start_ + (j + 1) * period_ + lateness_; }
  SteadyClock::time_point start_;
  std::chrono::nanoseconds period_, lateness_;
  msg::Measurement sample_;
};

// realtime.delayed_wait_us: a plant whose torque of step k-1 comes 15 ms
// after its release of step k (20 ms period) gets it when it waits 18 ms (the
// channel sleeps until it comes: whatever the host, by construction), and
// holds the torque of k-2 - a deadline miss - when it does not wait (unless
// the host woke it 15 ms late). The steps that got it by waiting are counted
// (delayed_inputs_waited): what the wait hides.
TEST(ExecutorRealtime, AComponentThatWaitsForALateDelayedInputGetsItInsteadOfTheOneBefore) {
  using std::chrono::milliseconds;
  int64_t waited_steps = -1;
  auto run = [&waited_steps](int64_t wait_us, std::vector<double>& seen) {
    std::vector<std::unique_ptr<Component>> cs;
    cs.push_back(std::make_unique<Adder>("plant", "torque", Delay::kDelayed, "state"));
    RealtimeOptions options;
    options.start = SteadyClock::now() + milliseconds(5);
    options.policies["plant"].delayed_wait_us = wait_us;
    OneRemoteTopicTransport t("torque",
                              std::make_shared<LateByChannel>(options.start, milliseconds(20), milliseconds(15)));
    Executor ex(chain(std::move(cs)), t, {0, 0, 20'000'000}, {{"torque", RemoteProducer{"fault_injector", 1}}});
    std::map<std::string, ComponentTiming> timing;
    EXPECT_TRUE(ex.run_realtime(10, options, timing).completed());
    seen = static_cast<Adder*>(ex.find("plant"))->seen_;
    waited_steps = timing["plant"].delayed_inputs_waited;
    return timing["plant"].deadline_misses;
  };
  std::vector<double> waited, not_waited;
  EXPECT_EQ(run(18'000, waited), 0);
  EXPECT_EQ(waited_steps, 9) << "steps 1-9 each got the torque of the step before 15 ms after their release";
  ASSERT_EQ(waited.size(), 10u);
  for (int k = 1; k < 10; ++k) EXPECT_EQ(waited[k], k) << "step " << k << ": the torque of step k-1, plus 1";
  // Without the wait each step holds the torque before (a process woken more
  // than 15 ms late would find it there: only most steps are asserted).
  const int64_t misses = run(0, not_waited);
  EXPECT_GE(misses, 7);
  EXPECT_EQ(waited_steps, 0) << "without the wait no step uses a torque published after its release";
  int held = 0;
  for (int k = 1; k < 10; ++k) held += not_waited[k] == k - 1 ? 1 : 0;
  EXPECT_GE(held, 7);
}

// realtime.pause_after_us: a plant whose first step begins 100 ms late (five
// 20 ms periods: its process was stopped) moves every release later by those
// five periods (whether it then runs on time is the host's); without it, it
// runs the late steps back to back, each past its deadline (already passed:
// by construction).
TEST(ExecutorRealtime, AComponentLateByMoreThanItsPauseLimitMovesTheRunsReleasesLater) {
  using std::chrono::milliseconds;
  auto run = [](int64_t pause_after_us, std::atomic<int64_t>& shift) {
    std::vector<std::unique_ptr<Component>> cs;
    cs.push_back(std::make_unique<Adder>("plant", "", Delay::kSameStep, "state"));
    LocalTransport t;
    Executor ex(chain(std::move(cs)), t, {0, 0, 20'000'000});
    RealtimeOptions options;
    options.start = SteadyClock::now() - milliseconds(100) - std::chrono::microseconds(500);
    options.policies["plant"].pause_after_us = pause_after_us;
    options.pause_shift_ns = &shift;
    std::map<std::string, ComponentTiming> timing;
    EXPECT_TRUE(ex.run_realtime(10, options, timing).completed());
    return timing["plant"];
  };
  std::atomic<int64_t> shift{0};
  const ComponentTiming paused = run(30'000, shift);
  // Five whole periods, or more where the host held this thread up (it is
  // then that much later): whole periods, and the same shift everywhere.
  EXPECT_GE(paused.pauses, 1);
  EXPECT_GE(paused.paused_ns, 100'000'000) << "five whole periods at least";
  EXPECT_EQ(paused.paused_ns % 20'000'000, 0) << "whole periods";
  EXPECT_EQ(shift.load(), paused.paused_ns) << "shared with the run's other processes";
  ASSERT_GE(paused.release_shifts.size(), 1u);
  EXPECT_EQ(paused.release_shifts[0].first, 0) << "from step 0 on";
  EXPECT_EQ(paused.release_shifts.back().second, paused.paused_ns);

  std::atomic<int64_t> no_shift{0};
  const ComponentTiming caught_up = run(0, no_shift);
  EXPECT_EQ(caught_up.pauses, 0);
  EXPECT_EQ(no_shift.load(), 0);
  EXPECT_GE(caught_up.overruns, 5) << "steps 0-4 run back to back, past their deadlines";
}

}  // namespace
}  // namespace sbw

namespace sbw {
namespace {

// A manipulator that adds 100 to y of the samples of steps 2 and 3.
class AddHundred final : public SampleManipulator {
 public:
  const void* deliver(const void* produced, int64_t step) override {
    if (step != 2 && step != 3) return produced;
    copy_ = *static_cast<const msg::Measurement*>(produced);
    copy_.y(copy_.y() + 100.0);
    count();
    return &copy_;
  }

 private:
  msg::Measurement copy_;
};

// Drops the sample of step 2: the consumer keeps the one of step 1.
class DropTwo final : public SampleManipulator {
 public:
  const void* deliver(const void* produced, int64_t step) override { return step == 2 ? nullptr : produced; }
};

TEST(Executor, DeliveryFaultsChangeWhatOneConsumerGetsAndNothingElse) {
  std::vector<std::unique_ptr<Component>> cs;
  cs.push_back(std::make_unique<Adder>("source", "", Delay::kSameStep, "s"));
  cs.push_back(std::make_unique<Adder>("faulty", "s", Delay::kSameStep, "f"));
  cs.push_back(std::make_unique<Adder>("clean", "s", Delay::kSameStep, "c"));
  LocalTransport t;
  Executor ex(chain(std::move(cs)), t, {});
  ASSERT_TRUE(ex.attach_delivery_fault("faulty", "in", "plus100", std::make_unique<AddHundred>()));
  EXPECT_FALSE(ex.attach_delivery_fault("faulty", "no_such_port", "x", std::make_unique<AddHundred>()));
  ASSERT_TRUE(ex.run(5).completed());
  // source: 1, 101, 201, 301, 401; the faulty reader gets +100 on steps 2 and 3 only.
  EXPECT_EQ(static_cast<Adder*>(ex.find("faulty"))->seen_, (std::vector<double>{2, 102, 302, 402, 402}));
  EXPECT_EQ(static_cast<Adder*>(ex.find("clean"))->seen_, (std::vector<double>{2, 102, 202, 302, 402}));
  EXPECT_EQ(ex.fault_events().at("plus100"), 2);
  // reset() restarts the chain too.
  ex.reset();
  ASSERT_TRUE(ex.run(5).completed());
  EXPECT_EQ(static_cast<Adder*>(ex.find("faulty"))->seen_, (std::vector<double>{2, 102, 302, 402, 402}));
}

TEST(Executor, ALostSampleLeavesTheConsumerWithTheLastOneItGot) {
  std::vector<std::unique_ptr<Component>> cs;
  cs.push_back(std::make_unique<Adder>("source", "", Delay::kSameStep, "s"));
  cs.push_back(std::make_unique<Adder>("reader", "s", Delay::kSameStep, "r"));
  LocalTransport t;
  Executor ex(chain(std::move(cs)), t, {});
  ASSERT_TRUE(ex.attach_delivery_fault("reader", "in", "drop", std::make_unique<DropTwo>()));
  ASSERT_TRUE(ex.run(4).completed());
  EXPECT_EQ(static_cast<Adder*>(ex.find("reader"))->seen_, (std::vector<double>{2, 102, 102, 302}));
}

}  // namespace
}  // namespace sbw
