// The fault library, judged from the recording: each kind changes the
// recorded signals exactly where and how its schedule says, and nothing
// outside its windows. Every run is the paper scenario for 2 s (its own
// intermittent fault starts at 5 s, so it is not active here) plus one fault.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "test_support/deployments.h"

namespace sbw {
namespace {

constexpr int64_t kOnset = 500, kEnd = 1000;  // the window of most faults below: [0.5, 1.0) s
const char* const kWindow = "{once: {start: 0.5, duration: 0.5}}";

struct FaultRun {
  testing::Recording rec;
  nlohmann::json summary;
  double at(int64_t row, const std::string& column) const {
    return rec.row(static_cast<std::size_t>(row))[rec.column(column)];
  }
};

FaultRun run(const Overrides& overrides, const std::string& tag) {
  testing::FinishedRun r = testing::run_to_files("paper.yaml", tag, overrides);
  FaultRun out{r.recording, r.summary};
  std::filesystem::remove_all(r.dir);
  return out;
}

const FaultRun& baseline() {
  static const FaultRun b = run({set_duration(2.0)}, "fault_baseline");
  return b;
}

// One fault entry, as the YAML text of `faults.f`.
FaultRun with_fault(const std::string& entry, Overrides more = {}) {
  Overrides o = {set_duration(2.0), {"faults.f", entry}};
  o.insert(o.end(), more.begin(), more.end());
  return run(o, "fault");
}

// Before the onset every recorded value equals the run without the fault.
void expect_unchanged_before(const FaultRun& r, int64_t onset) {
  const FaultRun& b = baseline();
  for (int64_t k = 0; k < onset; ++k)
    for (const std::string& c : b.rec.names) ASSERT_EQ(r.at(k, c), b.at(k, c)) << c << " at step " << k;
}

void expect_active_column(const FaultRun& r, int64_t onset, int64_t end) {
  for (int64_t k = 0; k < 2000; ++k) ASSERT_EQ(r.at(k, "f.active"), (k >= onset && k < end) ? 1.0 : 0.0) << k;
}

// --- sensor ------------------------------------------------------------------------------

// A sensor fault on measurement.y: what the consumers got is f(y) in the window, y outside.
template <class F>
void check_sensor(const std::string& kind, const std::string& params, F expected) {
  SCOPED_TRACE(kind);
  const FaultRun r =
      with_fault("{kind: " + kind + ", target: measurement.y, schedule: " + kWindow + ", params: " + params + "}");
  expect_unchanged_before(r, kOnset);
  expect_active_column(r, kOnset, kEnd);
  for (int64_t k = 0; k < 2000; ++k) {
    const double y = r.at(k, "y"), got = r.at(k, "measurement.delivered.y");
    if (k >= kOnset && k < kEnd)
      ASSERT_EQ(got, expected(k, y, r)) << k;
    else
      ASSERT_EQ(got, y) << "outside the window the consumers get y, step " << k;
  }
  // The loop saw it: the estimate leaves the fault-free run once the window starts.
  EXPECT_NE(r.at(kOnset + 1, "x_hat_1"), baseline().at(kOnset + 1, "x_hat_1"));
  EXPECT_EQ(r.summary["faults"]["f"]["active_steps"], kEnd - kOnset);
}

TEST(SensorFaults, Bias) {
  check_sensor("sensor.bias", "{bias: 0.01}", [](int64_t, double y, const FaultRun&) { return y + 0.01; });
}
TEST(SensorFaults, Scale) {
  check_sensor("sensor.scale", "{factor: 1.5}", [](int64_t, double y, const FaultRun&) { return y * 1.5; });
}
TEST(SensorFaults, Drift) {
  check_sensor("sensor.drift", "{rate: 0.02}", [](int64_t k, double y, const FaultRun&) {
    return y + 0.02 * (static_cast<double>(k - kOnset) * 0.001);
  });
}
TEST(SensorFaults, Freeze) {
  check_sensor("sensor.freeze", "{}", [](int64_t, double, const FaultRun& r) { return r.at(kOnset - 1, "y"); });
}
TEST(SensorFaults, Quantization) {
  check_sensor("sensor.quantization", "{resolution: 0.005}",
               [](int64_t, double y, const FaultRun&) { return 0.005 * std::round(y / 0.005); });
}
TEST(SensorFaults, NoiseBurstIsSeededAndOnlyInsideTheWindow) {
  const std::string entry =
      std::string("{kind: sensor.noise, target: measurement.y, schedule: ") + kWindow + ", params: {std: 0.001}}";
  const FaultRun a = with_fault(entry), b = with_fault(entry), c = with_fault(entry, {set_seed(2)});
  expect_unchanged_before(a, kOnset);
  double sum_sq = 0;
  for (int64_t k = 0; k < 2000; ++k) {
    const double d = a.at(k, "measurement.delivered.y") - a.at(k, "y");
    if (k < kOnset || k >= kEnd)
      ASSERT_EQ(d, 0.0) << k;
    else
      sum_sq += d * d;
    ASSERT_EQ(a.at(k, "measurement.delivered.y"), b.at(k, "measurement.delivered.y")) << "same seed, same bits";
  }
  const double rms = std::sqrt(sum_sq / static_cast<double>(kEnd - kOnset));
  EXPECT_NEAR(rms, 0.001, 0.0002) << "the burst has the configured standard deviation";
  EXPECT_NE(a.at(kOnset + 3, "measurement.delivered.y") - a.at(kOnset + 3, "y"),
            c.at(kOnset + 3, "measurement.delivered.y") - c.at(kOnset + 3, "y"))
      << "another seed, other noise";
}
TEST(SensorFaults, SpikesAreRareOutliersOfTheConfiguredSize) {
  const FaultRun r = with_fault(std::string("{kind: sensor.spike, target: measurement.y, schedule: ") + kWindow +
                                ", params: {amplitude: 0.05, probability: 0.1}}");
  int spikes = 0;
  for (int64_t k = 0; k < 2000; ++k) {
    const double d = r.at(k, "measurement.delivered.y") - r.at(k, "y");
    if (d == 0.0) continue;
    ASSERT_TRUE(k >= kOnset && k < kEnd) << k;
    ASSERT_NEAR(std::fabs(d), 0.05, 1e-12) << k;
    ++spikes;
  }
  EXPECT_GT(spikes, 25);  // 500 steps x 0.1
  EXPECT_LT(spikes, 80);
  EXPECT_EQ(r.summary["faults"]["f"]["delivery_events"].get<int64_t>(), 2 * (kEnd - kOnset))
      << "both consumers of measurement (observer, controller) got the window";
}

// --- communication ---------------------------------------------------------------------

// A communication fault on `estimate` (read by the controller): `expected(k)` is
// the produced row whose x_hat_1 the controller got at step k.
template <class F>
void check_communication(const std::string& kind, const std::string& params, F expected_row) {
  SCOPED_TRACE(kind);
  const FaultRun r =
      with_fault("{kind: " + kind + ", target: estimate, schedule: " + kWindow + ", params: " + params + "}");
  expect_unchanged_before(r, kOnset);
  expect_active_column(r, kOnset, kEnd);
  for (int64_t k = 0; k < 2000; ++k) {
    const int64_t row = (k >= kOnset && k < kEnd) ? expected_row(k) : k;
    ASSERT_EQ(r.at(k, "estimate.delivered.x_hat_1"), r.at(row, "x_hat_1")) << "step " << k;
    ASSERT_EQ(r.at(k, "estimate.delivered.x_hat_2"), r.at(row, "x_hat_2")) << "step " << k;
  }
}

TEST(CommunicationFaults, DropHoldsTheLastSampleDelivered) {
  check_communication("communication.drop", "{}", [](int64_t) { return kOnset - 1; });
}
TEST(CommunicationFaults, DelayGivesTheSampleOfNStepsBefore) {
  check_communication("communication.delay", "{steps: 3}", [](int64_t k) { return k - 3; });
}
TEST(CommunicationFaults, StaleRepeatsOneOldSample) {
  check_communication("communication.stale", "{age: 10}", [](int64_t) { return kOnset - 10; });
}
TEST(CommunicationFaults, ReorderMakesEveryOtherSampleLate) {
  check_communication("communication.reorder", "{}", [](int64_t k) { return (k - kOnset) % 2 == 0 ? k - 1 : k; });
}
TEST(CommunicationFaults, DuplicatesAreDiscardedByTheStepIndexedReceiver) {
  const FaultRun r =
      with_fault(std::string("{kind: communication.duplicate, target: estimate, schedule: ") + kWindow + "}");
  const FaultRun& b = baseline();
  for (int64_t k = 0; k < 2000; ++k)
    for (const std::string& c : b.rec.names) ASSERT_EQ(r.at(k, c), b.at(k, c)) << c << " at step " << k;
  EXPECT_EQ(r.summary["faults"]["f"]["delivery_events"].get<int64_t>(), kEnd - kOnset)
      << "one copy discarded per sample";
}
TEST(CommunicationFaults, CorruptNanIsRejectedAndABitFlipGoesThrough) {
  // NaN: the receiver rejects the sample, the controller keeps the last one.
  check_communication("communication.corrupt", "{field: x_hat_2, mode: nan}", [](int64_t) { return kOnset - 1; });
  // Flipping the lowest mantissa bit of x_hat_2: a finite, slightly wrong value reaches the controller.
  const FaultRun r = with_fault(std::string("{kind: communication.corrupt, target: estimate, schedule: ") + kWindow +
                                ", params: {field: x_hat_2, mode: bitflip, bit: 0}}");
  for (int64_t k = kOnset; k < kEnd; ++k) {
    double v = r.at(k, "x_hat_2");
    uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    bits ^= 1;
    std::memcpy(&v, &bits, sizeof v);
    ASSERT_EQ(r.at(k, "estimate.delivered.x_hat_2"), v) << k;
    ASSERT_EQ(r.at(k, "estimate.delivered.x_hat_1"), r.at(k, "x_hat_1")) << "only the named field";
  }
}
TEST(CommunicationFaults, ARandomDropProbabilityIsSeeded) {
  const std::string entry = std::string("{kind: communication.drop, target: measurement, schedule: ") + kWindow +
                            ", params: {probability: 0.3}}";
  const FaultRun a = with_fault(entry), b = with_fault(entry, {set_seed(3)});
  auto dropped = [](const FaultRun& r) {
    std::vector<int64_t> steps;
    for (int64_t k = kOnset; k < kEnd; ++k)
      if (r.at(k, "measurement.delivered.y") != r.at(k, "y")) steps.push_back(k);
    return steps;
  };
  const auto da = dropped(a);
  EXPECT_GT(da.size(), 100u);
  EXPECT_LT(da.size(), 200u);
  EXPECT_NE(da, dropped(b));
  EXPECT_EQ(da, dropped(with_fault(entry))) << "same seed, same drops";
}

// --- actuator ----------------------------------------------------------------------------

template <class F>
void check_actuator(const std::string& kind, const std::string& params, F expected) {
  SCOPED_TRACE(kind);
  const FaultRun r =
      with_fault("{kind: " + kind + ", target: actuation, schedule: " + kWindow + ", params: " + params + "}");
  expect_unchanged_before(r, kOnset);
  expect_active_column(r, kOnset, kEnd);
  for (int64_t k = 0; k < 2000; ++k) {
    const double u_m = r.at(k, "u_m"), u = r.at(k, "u");
    if (k >= kOnset && k < kEnd)
      ASSERT_EQ(u, expected(k, u_m, r)) << k;
    else
      ASSERT_EQ(u, u_m) << "outside the window u = u_m, step " << k;
  }
  // The plant applied it: tau_motor of step k + 1 is u of step k.
  for (int64_t k = kOnset; k < kEnd; ++k) ASSERT_EQ(r.at(k + 1, "tau_motor"), r.at(k, "u")) << k;
}

TEST(ActuatorFaults, Effectiveness) {
  check_actuator("actuator.effectiveness", "{eta: 0.5, u_k: 3}",
                 [](int64_t, double u_m, const FaultRun&) { return 0.5 * u_m + 3.0; });
}
TEST(ActuatorFaults, TotalLoss) {
  check_actuator("actuator.total_loss", "{}", [](int64_t, double, const FaultRun&) { return 0.0; });
}
TEST(ActuatorFaults, Stuck) {
  check_actuator("actuator.stuck", "{}", [](int64_t, double, const FaultRun& r) { return r.at(kOnset - 1, "u"); });
}
TEST(ActuatorFaults, Saturation) {
  check_actuator("actuator.saturation", "{limit: 2}",
                 [](int64_t, double u_m, const FaultRun&) { return std::clamp(u_m, -2.0, 2.0); });
}
TEST(ActuatorFaults, Drift) {
  check_actuator("actuator.drift", "{rate: 20}", [](int64_t k, double u_m, const FaultRun&) {
    return 1.0 * u_m + (0.0 + 1.0 * 20.0 * (static_cast<double>(k - kOnset) * 0.001));
  });
}
TEST(ActuatorFaults, OscillatingBias) {
  check_actuator("actuator.oscillating_bias", "{amplitude: 4, frequency: 30}",
                 [](int64_t k, double u_m, const FaultRun&) {
                   return 1.0 * u_m + (0.0 + 1.0 * 4.0 * std::sin(30.0 * (static_cast<double>(k - kOnset) * 0.001)));
                 });
}

// --- environment ------------------------------------------------------------------------

// The plant's parameters over the period that ends at step k are those of step k - 1.
TEST(EnvironmentFaults, CorneringStiffnessChangesTheAligningTorqueInTheWindowOnly) {
  const FaultRun r = with_fault(std::string("{kind: environment.cornering_stiffness, target: plant, schedule: ") +
                                kWindow + ", params: {factor: 0.4}}");
  expect_unchanged_before(r, kOnset + 1);
  // tau_a = C_f (t_m + t_p)(delta_f - beta - l_f r / v_x), eq. (3), with C_f = 30000 (x 0.4 in the window).
  const double vx = 30.0 / 3.6, lf = 1.0151, trail = 0.016 + 0.028;
  for (int64_t k = 1; k < 2000; ++k) {
    const bool faulty = k - 1 >= kOnset && k - 1 < kEnd;
    const double cf = faulty ? 30000.0 * 0.4 : 30000.0;
    const double expected = cf * trail * (r.at(k, "delta_f") - r.at(k, "beta") - lf * r.at(k, "yaw_rate") / vx);
    ASSERT_NEAR(r.at(k, "tau_align"), expected, 1e-9 * std::fabs(expected) + 1e-12) << k;
  }
}
TEST(EnvironmentFaults, FrictionAndSpeed) {
  const FaultRun f = with_fault(std::string("{kind: environment.friction, target: plant, schedule: ") + kWindow +
                                ", params: {factor: 3}}");
  for (int64_t k = 1; k < 2000; ++k) {
    const bool faulty = k - 1 >= kOnset && k - 1 < kEnd;
    const double dd = f.at(k, "delta_f_dot");
    const double expected = dd > 0 ? (faulty ? 15.0 : 5.0) : dd < 0 ? (faulty ? -15.0 : -5.0) : 0.0;
    ASSERT_EQ(f.at(k, "tau_friction"), expected) << k;
  }
  const FaultRun v = with_fault(std::string("{kind: environment.speed, target: plant, schedule: ") + kWindow +
                                ", params: {v_x_kmh: 90}}");
  expect_unchanged_before(v, kOnset + 1);
  const double trail = 0.016 + 0.028, lf = 1.0151;
  for (int64_t k = 1; k < 2000; ++k) {
    const bool faulty = k - 1 >= kOnset && k - 1 < kEnd;
    const double vx = (faulty ? 90.0 : 30.0) / 3.6;
    const double expected = 30000.0 * trail * (v.at(k, "delta_f") - v.at(k, "beta") - lf * v.at(k, "yaw_rate") / vx);
    ASSERT_NEAR(v.at(k, "tau_align"), expected, 1e-9 * std::fabs(expected) + 1e-12) << k;
  }
}

// --- schedules -----------------------------------------------------------------------------

TEST(FaultSchedules, ARampRisesLinearlyAndIsRecorded) {
  const FaultRun r = with_fault(
      "{kind: sensor.bias, target: measurement.y, schedule: {ramp: {start: 0.5, duration: 0.1, plateau: 0.2}}, "
      "params: {bias: 0.01}}");
  for (int64_t k = 0; k < 2000; ++k) {
    const double level = k < 500 || k >= 800 ? 0.0 : std::min(1.0, static_cast<double>(k - 500 + 1) / 100.0);
    ASSERT_EQ(r.at(k, "f.level"), level) << k;
    const double y = r.at(k, "y");
    const double expected = level == 0 ? y : y + level * 0.01;
    ASSERT_DOUBLE_EQ(r.at(k, "measurement.delivered.y"), expected) << k;
  }
}
TEST(FaultSchedules, RandomWindowsDependOnTheSeed) {
  const std::string entry =
      "{kind: sensor.bias, target: measurement.y, schedule: {random: {rate: 5, mean_duration: 0.05}}, "
      "params: {bias: 0.01}}";
  auto active = [&](int64_t seed) {
    const FaultRun r = with_fault(entry, {set_seed(seed)});
    std::vector<double> v;
    for (int64_t k = 0; k < 2000; ++k) v.push_back(r.at(k, "f.active"));
    return v;
  };
  const auto a = active(1);
  EXPECT_EQ(a, active(1));
  EXPECT_NE(a, active(2));
  EXPECT_GT(std::count(a.begin(), a.end(), 1.0), 100);
}

// --- invalid entries: a located error naming the fault and the key ------------------------

std::string error_of(const std::string& entry, Overrides more = {}) {
  Overrides o = {set_duration(2.0), {"faults.f", entry}};
  o.insert(o.end(), more.begin(), more.end());
  try {
    const Deployment d = testing::load_repo_deployment("paper.yaml", o);
    check_wiring(d, builtin_components());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(FaultErrors, EachNamesTheFaultAndTheKey) {
  const std::string f = "--set faults.f=";
  auto starts = [](const std::string& e, const std::string& with) { return e.find(with) != std::string::npos; };
  std::string e = error_of("{kind: sensor.biass, target: measurement.y, schedule: {once: {start: 0}}}");
  EXPECT_TRUE(starts(e, "faults.f.kind: unknown fault kind 'sensor.biass' (known kinds: actuator.drift")) << e;
  e = error_of("{kind: sensor.bias, target: measurment.y, schedule: {once: {start: 0}}}");
  EXPECT_TRUE(starts(e, "faults.f.target: no component publishes topic 'measurment' (published: tracking, reference"))
      << e;
  e = error_of("{kind: sensor.bias, target: measurement.z, schedule: {once: {start: 0}}}");
  EXPECT_TRUE(starts(e, "faults.f.target: topic 'measurement' (Measurement) has no field 'z' (fields: y)")) << e;
  e = error_of("{kind: sensor.bias, target: measurement.y, schedule: {once: {start: 3}}}");
  EXPECT_TRUE(starts(e, "faults.f.schedule.once.start: starts at 3 s, at or after the end of the run (2 s)")) << e;
  e = error_of(
      "{kind: communication.drop, target: measurement, schedule: {once: {start: 0}}, params: {probability: 1.5}}");
  EXPECT_TRUE(starts(e, "faults.f.params.probability: must be in [0, 1], got 1.5")) << e;
  e = error_of("{kind: actuator.stuck, target: actuation, schedule: {once: {start: 0}}, consumers: [plant]}");
  EXPECT_TRUE(starts(e, "faults.f.consumers: only sensor and communication faults act on consumers")) << e;
  e = error_of("{kind: timing.skip, target: sensor, schedule: {once: {start: 0}}}");
  EXPECT_TRUE(starts(e, "faults.f.kind: timing faults act in mode: realtime only")) << e;
  e = error_of("{kind: sensor.bias, target: measurement.y, schedule: {sometimes: {}}}");
  EXPECT_TRUE(starts(e, "faults.f.schedule.sometimes: unknown schedule (known: once, periodic, random, ramp)")) << e;
  // A stray key beside the schedule's form is named, and so are two forms.
  e = error_of("{kind: sensor.bias, target: measurement.y, schedule: {once: {start: 0}, every: 2}}");
  EXPECT_TRUE(starts(e, "faults.f.schedule.every: unknown key (a schedule is exactly one of: once, periodic")) << e;
  e = error_of(
      "{kind: sensor.bias, target: measurement.y, schedule: {once: {start: 0}, ramp: {start: 1, duration: 1}}}");
  EXPECT_TRUE(starts(e, "faults.f.schedule: has once and ramp: a schedule is exactly one of")) << e;
  e = error_of("{kind: sensor.bias, target: measurement.y, schedule: {once: {start: 0}}, params: {offset: 1}}");
  EXPECT_TRUE(starts(e, "faults.f.params.offset: unknown key (known keys here: bias)")) << e;
  e = error_of("{kind: environment.friction, target: sensor, schedule: {once: {start: 0}}}");
  EXPECT_TRUE(starts(e, "faults.f.target: component 'sensor' does not take environment faults (a plant does)")) << e;
  e = error_of(
      "{kind: communication.corrupt, target: estimate, schedule: {once: {start: 0}}, params: {field: x_hat_9}}");
  EXPECT_TRUE(starts(e, "faults.f.params.field: topic type StateEstimate has no field 'x_hat_9'")) << e;
  // The override names itself as the place.
  EXPECT_EQ(e.rfind(f, 0), 0u) << e;
}

}  // namespace
}  // namespace sbw
