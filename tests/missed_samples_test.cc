// Missed samples (docs/faults.md, "Missed samples"): when no new sample reaches
// the observer or the controller for a few steps (lost, or late in real
// time), `missed_inputs: predict` - the default - keeps the section 5 loop in
// its funnel through bursts that throw it out when the old sample is reused
// as if current; and whenever every sample arrives the two settings give the
// same bits.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "test_support/deployments.h"

namespace sbw {
namespace {

const Overrides kReuse = {{"components.observer.params.missed_inputs", "reuse"},
                          {"components.controller.params.missed_inputs", "reuse"}};

// Bursts of lost samples of `topic` to `consumers`: Poisson onsets, 10 per
// second from 1 s, exponential lengths of mean `burst` seconds.
Override lost_bursts(const std::string& topic, const std::string& consumers, double burst) {
  return {"faults.lost", "{kind: communication.drop, target: " + topic + ", consumers: " + consumers +
                             ", schedule: {random: {rate: 10, mean_duration: " + std::to_string(burst) +
                             ", start: 1}}}"};
}

testing::FinishedRun run(Overrides o, const Overrides& more = {}, const std::string& deployment = "paper.yaml") {
  o.insert(o.end(), more.begin(), more.end());
  testing::FinishedRun r = testing::run_to_files(deployment, "held_samples", o);
  std::filesystem::remove_all(r.dir);
  return r;
}

void expect_held_vs_diverged(const Overrides& fault) {
  const testing::FinishedRun predicted = run(fault);
  const testing::FinishedRun reused = run(fault, kReuse);
  EXPECT_EQ(predicted.summary["verdict"], "held");
  EXPECT_LT(predicted.summary["max_funnel_ratio"].get<double>(), 1.0);
  EXPECT_EQ(predicted.summary["steps_completed"], 30000);
  EXPECT_EQ(reused.summary["verdict"], "diverged")
      << "the bursts no longer break the loop that reuses: the test shows nothing";
  // Losses there were, and many: the same in both runs (the schedule is the seed's).
  const int64_t lost = predicted.summary["faults"]["lost"]["active_steps"].get<int64_t>();
  EXPECT_GT(lost, 1000);
}

TEST(MissedSamples, PredictedMeasurementsKeepTheLoopInTheFunnelThroughBurstsThatReusedOnesThrowItOutIn) {
  expect_held_vs_diverged({lost_bursts("measurement", "[observer, controller]", 0.008)});
}

TEST(MissedSamples, APredictedReferenceKeepsTheLoopInTheFunnelThroughBurstsThatAReusedOneThrowsItOutIn) {
  expect_held_vs_diverged({lost_bursts("reference", "[controller]", 0.016)});
}

// The ADRC baseline predicts the same way, from its extended state
// observer: y = z1 + (y - z1) of the last step that had a measurement.
TEST(MissedSamples, TheAdrcBaselinePredictedKeepsTheFunnelThroughBurstsThatReusedThrowItOutOf) {
  const std::string adrc =
      "{type: adrc_controller, params: {controller_bandwidth: 40.0, observer_bandwidth: 160.0, "
      "eso_substeps: 10, missed_inputs: ";
  const Override fault = lost_bursts("measurement", "[controller]", 0.008);
  const testing::FinishedRun predicted = run({{"components.controller", adrc + "predict}}"}, fault});
  const testing::FinishedRun reused = run({{"components.controller", adrc + "reuse}}"}, fault});
  EXPECT_EQ(predicted.summary["verdict"], "held");
  EXPECT_LT(predicted.summary["max_funnel_ratio"].get<double>(), 1.0);
  EXPECT_NE(reused.summary["verdict"], "held")
      << "the bursts no longer throw the reusing ADRC out: the test shows nothing";
  EXPECT_GT(reused.summary["max_funnel_ratio"].get<double>(), 1.0);
}

// The PID baseline carries a missed reference forward too (its held
// measurement it reuses: it has no estimate). Measured: through the bursts
// below the predicting PID keeps its funnel ratio of the run without losses
// (0.955), the reusing one leaves the funnel (1.97).
TEST(MissedSamples, ThePidBaselineCarriesAMissedReferenceForwardAndKeepsTheFunnelThatReusingItLeaves) {
  const Override fault = lost_bursts("reference", "[controller]", 0.016);
  const Override reuse = {"components.controller.params.missed_inputs", "reuse"};
  const testing::FinishedRun predicted = run({fault}, {}, "baseline-pid.yaml");
  const testing::FinishedRun reused = run({fault, reuse}, {}, "baseline-pid.yaml");
  EXPECT_EQ(predicted.summary["verdict"], "held");
  EXPECT_LT(predicted.summary["max_funnel_ratio"].get<double>(), 1.0);
  EXPECT_GT(predicted.summary["faults"]["lost"]["active_steps"].get<int64_t>(), 1000);
  EXPECT_NE(reused.summary["verdict"], "held")
      << "the bursts no longer throw the reusing PID out: the test shows nothing";
  EXPECT_GT(reused.summary["max_funnel_ratio"].get<double>(), 1.0);
  // Nothing lost: the two settings are the same bits.
  const testing::FinishedRun all_predicted = run({set_duration(5.0)}, {}, "baseline-pid.yaml");
  const testing::FinishedRun all_reused = run({set_duration(5.0), reuse}, {}, "baseline-pid.yaml");
  ASSERT_EQ(all_predicted.recording.rows.size(), 5000u);
  EXPECT_EQ(all_predicted.recording.rows, all_reused.recording.rows);
}

// A missed measurement is the last one moved along with the estimate: at a
// held step j the observer integrates with y = x_hat_1(j-1) + e_1(k0), k0 the
// last step with a new measurement, and publishes e_1(j) = y - x_hat_1(j).
TEST(MissedSamples, AMissedMeasurementIsTheLastOneMovedAlongWithTheEstimate) {
  const testing::FinishedRun r = run({set_duration(3.0),
                                      {"faults.lost",
                                       "{kind: communication.drop, target: measurement, "
                                       "schedule: {once: {start: 2.0, duration: 0.005}}}"}});
  const testing::Recording& rec = r.recording;
  const std::size_t x1 = rec.column("x_hat_1"), e1 = rec.column("e_1"), active = rec.column("lost.active");
  const int64_t k0 = 1999;  // the last step with a new measurement
  ASSERT_EQ(rec.row(k0)[active], 0.0);
  for (int64_t j = 2000; j < 2005; ++j) {
    ASSERT_EQ(rec.row(j)[active], 1.0) << j;
    const double y = rec.row(j - 1)[x1] + rec.row(k0)[e1];
    EXPECT_EQ(rec.row(j)[e1], y - rec.row(j)[x1]) << "step " << j;
  }
  // The first new measurement after the burst is used as it is.
  const double y_new = rec.row(2005)[rec.column("y")];
  EXPECT_EQ(rec.row(2005)[e1], y_new - rec.row(2005)[x1]);
}

// Nothing held: the settings are the same bits, also when every sample comes
// late by the same number of steps (a new sample each step, if an old one).
TEST(MissedSamples, WhenEverySampleArrivesPredictAndReuseGiveTheSameBits) {
  for (const Overrides& fault : {Overrides{}, Overrides{{"faults.late",
                                                         "{kind: communication.delay, target: measurement, "
                                                         "schedule: {once: {start: 1.0}}, params: {steps: 3}}"}}}) {
    Overrides o = {set_duration(5.0)};
    o.insert(o.end(), fault.begin(), fault.end());
    const testing::FinishedRun predicted = run(o);
    const testing::FinishedRun reused = run(o, kReuse);
    ASSERT_EQ(predicted.recording.names, reused.recording.names);
    ASSERT_EQ(predicted.recording.rows.size(), 5000u);
    for (std::size_t k = 0; k < predicted.recording.rows.size(); ++k)
      ASSERT_EQ(predicted.recording.rows[k], reused.recording.rows[k])
          << "step " << k << (fault.empty() ? "" : " (delayed)");
  }
}

}  // namespace
}  // namespace sbw
