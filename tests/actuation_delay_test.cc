// Torques applied late (docs/faults.md, "Torques applied late"): in a
// real-time run over DDS, a torque that reaches the plant after its release
// is applied one period later, and the plant holds the one before. In one
// process the same thing is a delivery fault on `actuation` with consumers
// [plant] only: the observer still gets every torque on time, as it does
// over the network. The DSC filter's time constant kappa decides whether the
// section 5 loop survives it: with kappa = 0.02 s (deployment/paper.yaml)
// one period of delay throws it out of its funnel, with the paper's own
// kappa = 0.1 s it holds. Both hold the funnel when every torque is on time.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_support/deployments.h"

namespace sbw {
namespace {

// From 1 s to the end of the 30 s run, on the plant's copy of the torque only.
Override late_torques(const std::string& kind, const std::string& params) {
  return {"faults.late_torque", "{kind: " + kind + ", target: actuation, consumers: [plant], params: " + params +
                                    ", schedule: {once: {start: 1, duration: 29}}}"};
}

nlohmann::json run_with_kappa(double kappa, const Overrides& fault) {
  Overrides o = {{"components.controller.params.kappa", "[" + std::to_string(kappa) + "]"}};
  o.insert(o.end(), fault.begin(), fault.end());
  testing::FinishedRun r = testing::run_to_files("paper.yaml", "actuation_delay", o);
  std::filesystem::remove_all(r.dir);
  return r.summary;
}

void expect_held(const nlohmann::json& s) {
  EXPECT_EQ(s["verdict"], "held");
  EXPECT_EQ(s["steps_completed"], 30000);
  EXPECT_LT(s["max_funnel_ratio"].get<double>(), 1.0);
  EXPECT_EQ(s["funnel_violations"]["count"], 0);
}

TEST(ActuationDelay, BothFilterTimeConstantsHoldTheFunnelWhenEveryTorqueIsOnTime) {
  expect_held(run_with_kappa(0.02, {}));
  expect_held(run_with_kappa(0.1, {}));
}

// The fault with kappa = 0.02 and with 0.1: the first diverges, the second
// holds; returns the second's summary.
nlohmann::json expect_only_the_fast_filter_diverges(const Override& fault) {
  const nlohmann::json fast = run_with_kappa(0.02, {fault});
  EXPECT_EQ(fast["verdict"], "diverged") << "kappa = 0.02 now survives " << fault.value << ": the test shows nothing";
  const nlohmann::json paper = run_with_kappa(0.1, {fault});
  expect_held(paper);
  return paper;
}

TEST(ActuationDelay, OnePeriodOfDelayThrowsTheFastFilterOutOfTheFunnelAndNotThePapersOwn) {
  const nlohmann::json paper = expect_only_the_fast_filter_diverges(late_torques("communication.delay", "{steps: 1}"));
  EXPECT_EQ(paper["faults"]["late_torque"]["active_steps"], 29000);
}

// Every other torque, at random, a period late: what a loaded real-time run
// looks like before it diverges (docs/benchmarks/distributed-experiments.md).
TEST(ActuationDelay, HalfTheTorquesAPeriodLateThrowTheFastFilterOutAndNotThePapersOwn) {
  const nlohmann::json paper =
      expect_only_the_fast_filter_diverges(late_torques("communication.drop", "{probability: 0.5}"));
  EXPECT_GT(paper["faults"]["late_torque"]["delivery_events"].get<int64_t>(), 10000);
}

}  // namespace
}  // namespace sbw
