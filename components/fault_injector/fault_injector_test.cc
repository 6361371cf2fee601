// Schedules of faults in integer steps, and the fault injector's torque
// (eq. 6-7) under each actuator fault kind, to the step.
#include "builtin/builtin.h"
#include "fault_injector/fault_injector.h"

#include <gtest/gtest.h>

#include "test_support/component_harness.h"
#include "test_support/deployments.h"

namespace sbw {
namespace {

constexpr int64_t kMs = 1'000'000;

ScheduleSpec periodic(double period, double duty, double phase) {
  ScheduleSpec s;
  s.form = ScheduleSpec::Form::kPeriodic;
  s.periodic = {period, duty, phase};
  return s;
}

TEST(FaultSchedule, ThePapersIntermittentFaultIsPeriodicTenSecondsHalfDutyPhaseFive) {
  const FaultSchedule s(periodic(10.0, 0.5, 5.0), kMs, 35000, 1, {});
  // [5,10), [15,20), [25,30) faulty; [0,5), [10,15), [20,25) healthy.
  for (int64_t k = 0; k < 35000; ++k) {
    const bool expect = (k >= 5000 && k < 10000) || (k >= 15000 && k < 20000) || (k >= 25000 && k < 30000);
    ASSERT_EQ(s.active(k), expect) << "step " << k;
    ASSERT_EQ(s.level(k), expect ? 1.0 : 0.0);
  }
  EXPECT_EQ(s.onset(17000), 15000);
  EXPECT_EQ(s.active_steps(), 15000);
}

TEST(FaultSchedule, OnceIsHalfOpenAndRampRisesToOne) {
  ScheduleSpec once;
  once.form = ScheduleSpec::Form::kOnce;
  once.once = {1.5, 0.5};
  const FaultSchedule s(once, kMs, 3000, 1, {});
  EXPECT_FALSE(s.active(1499));
  EXPECT_TRUE(s.active(1500));
  EXPECT_TRUE(s.active(1999));
  EXPECT_FALSE(s.active(2000));
  ScheduleSpec ramp;
  ramp.form = ScheduleSpec::Form::kRamp;
  ramp.ramp = {1.0, 0.004, 0.002};
  const FaultSchedule r(ramp, kMs, 3000, 1, {});
  EXPECT_EQ(r.level(999), 0.0);
  EXPECT_EQ(r.level(1000), 0.25);
  EXPECT_EQ(r.level(1001), 0.5);
  EXPECT_EQ(r.level(1003), 1.0);
  EXPECT_EQ(r.level(1005), 1.0);
  EXPECT_FALSE(r.active(1006)) << "4 ms of ramp, 2 ms of hold";
}

TEST(FaultSchedule, RandomOnsetsAreSeeded) {
  ScheduleSpec rnd;
  rnd.form = ScheduleSpec::Form::kRandom;
  rnd.random = {2.0, 0.1, 0.0, -1};
  auto pattern = [&](uint64_t seed) {
    const FaultSchedule s(rnd, kMs, 30000, seed, {});
    std::vector<bool> v;
    for (int64_t k = 0; k < 30000; ++k) v.push_back(s.active(k));
    return v;
  };
  EXPECT_EQ(pattern(7), pattern(7));
  EXPECT_NE(pattern(7), pattern(8));
  const FaultSchedule s(rnd, kMs, 30000, 7, {});
  // 2 onsets/s x 0.1 s mean over 30 s: about 6 s active (a loose check: the onsets are random).
  EXPECT_GT(s.active_steps(), 2000);
  EXPECT_LT(s.active_steps(), 12000);
}

TEST(FaultSchedule, TimesMustBeWholePeriodsAndInsideTheRun) {
  ScheduleSpec once;
  once.form = ScheduleSpec::Form::kOnce;
  once.once = {0.0015, 1.0};
  ConfigLocation at;
  at.file = "f.yaml";
  at.path = "faults.x.schedule";
  at.line = 3;
  try {
    FaultSchedule(once, kMs, 1000, 1, at);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "f.yaml:3: faults.x.schedule.once.start: must be a whole number of periods (0.001 s), got 0.0015 s");
  }
  once.once = {2.0, 1.0};
  try {
    FaultSchedule(once, kMs, 1000, 1, at);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "f.yaml:3: faults.x.schedule.once.start: starts at 2 s, at or after the end of the run (1 s)");
  }
}

// The fault injector of a deployment with `faults`, driven step by step.
struct Injector {
  explicit Injector(const std::string& faults_yaml, int64_t steps = 10) {
    const std::string yaml = "period: 0.001\nduration: " + std::to_string(steps * 0.001) +
                             "\ncomponents:\n  fi: {type: fault_injector}\n" + "faults:\n" + faults_yaml;
    d = testing::parse_text(yaml);
    // The fault injector alone, with the deployment's faults.
    DeploymentGraph graph(d, builtin_components(), BuildOptions{"", {}, "", /*check_wiring=*/false});
    for (auto& sc : graph.take_components())
      if (sc.component->name() == "fi") h = std::make_unique<testing::ComponentHarness>(std::move(sc.component));
  }
  const msg::Actuation& step(int64_t k, double u_m) {
    msg::ActuatorCommand c;
    c.u_m(u_m);
    h->feed("command", k, c);
    EXPECT_TRUE(h->step(k).is_ok());
    return h->output<msg::Actuation>("actuation");
  }
  Deployment d;
  std::unique_ptr<testing::ComponentHarness> h;
};

TEST(FaultInjector, EffectivenessIsEtaTimesCommandPlusBiasInsideTheWindowOnly) {
  Injector f(
      "  e: {kind: actuator.effectiveness, target: actuation, schedule: {once: {start: 0.002, duration: 0.002}},"
      " params: {eta: 0.8, u_k: 5}}\n");
  for (int64_t k = 0; k < 6; ++k) {
    const auto& a = f.step(k, 10.0);
    const bool faulty = k == 2 || k == 3;
    EXPECT_EQ(a.u(), faulty ? 0.8 * 10.0 + 5.0 : 10.0) << k;
    EXPECT_EQ(a.eta(), faulty ? 0.8 : 1.0) << k;
    EXPECT_EQ(a.u_k(), faulty ? 5.0 : 0.0) << k;
  }
}

TEST(FaultInjector, StuckHoldsTheTorqueOfTheStepBeforeTheWindow) {
  Injector f("  s: {kind: actuator.stuck, target: actuation, schedule: {once: {start: 0.003, duration: 0.003}}}\n");
  const double u_m[] = {1, 2, 3, 4, 5, 6, 7, 8};
  const double want[] = {1, 2, 3, 3, 3, 3, 7, 8};
  for (int64_t k = 0; k < 8; ++k) EXPECT_EQ(f.step(k, u_m[k]).u(), want[k]) << k;
}

TEST(FaultInjector, TotalLossSaturationDriftAndOscillatingBias) {
  Injector loss(
      "  l: {kind: actuator.total_loss, target: actuation, schedule: {once: {start: 0.001, duration: 0.001}}}\n");
  EXPECT_EQ(loss.step(0, 9.0).u(), 9.0);
  EXPECT_EQ(loss.step(1, 9.0).u(), 0.0);
  EXPECT_EQ(loss.step(2, 9.0).u(), 9.0);
  Injector sat(
      "  s: {kind: actuator.saturation, target: actuation, schedule: {once: {start: 0.0}}, params: {limit: 4}}\n");
  EXPECT_EQ(sat.step(0, 9.0).u(), 4.0);
  EXPECT_EQ(sat.step(1, -9.0).u(), -4.0);
  EXPECT_EQ(sat.step(2, 3.0).u(), 3.0);
  Injector drift(
      "  d: {kind: actuator.drift, target: actuation, schedule: {once: {start: 0.002}}, params: {rate: 1000}}\n");
  EXPECT_EQ(drift.step(1, 0.0).u(), 0.0);
  EXPECT_EQ(drift.step(2, 0.0).u(), 0.0) << "tau = 0 at the onset";
  EXPECT_DOUBLE_EQ(drift.step(3, 0.0).u(), 1.0) << "1000 N m/s x 1 ms";
  EXPECT_DOUBLE_EQ(drift.step(5, 0.0).u_k(), 3.0);
  Injector osc(
      "  o: {kind: actuator.oscillating_bias, target: actuation, schedule: {once: {start: 0.0}}, "
      "params: {amplitude: 2, frequency: 500}}\n");
  for (int64_t k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(osc.step(k, 1.0).u(), 1.0 + 2.0 * std::sin(500.0 * 0.001 * k)) << k;
}

TEST(FaultInjector, AFaultWithoutAFaultInjectorForItsTopicIsAnError) {
  try {
    DeploymentGraph(
        testing::parse_text(
            "components:\n  r: {type: reference}\n"
            "faults:\n  f:\n    kind: actuator.stuck\n    target: reference\n    schedule: {once: {start: 0}}\n",
            "t.yaml"),
        builtin_components());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(),
                 "t.yaml:6: faults.f.target: no fault_injector produces topic 'reference': an actuator fault "
                 "acts in the fault injector that publishes its target");
  }
}

}  // namespace
}  // namespace sbw
