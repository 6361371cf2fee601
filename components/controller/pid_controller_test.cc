// The baseline PID: its terms by hand, anti-windup, and the closed loop on
// the paper scenario (figures quoted in docs/reproduction/README.md).
#include "builtin/builtin.h"
#include "controller/pid_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "test_support/component_harness.h"
#include "test_support/deployments.h"

namespace sbw {
namespace {

struct Pid {
  testing::ComponentHarness h;
  explicit Pid(const PidController::Params& p)
      : h(std::make_unique<PidController>("pid", p, BuildContext{0, 1'000'000, 1, 10, ""})) {}
  double step(int64_t k, double y_d, double y) { return testing::step_tracking_controller(h, k, y_d, y); }
};

TEST(PidController, TermsByHand) {
  PidController::Params p;
  p.kp = 2;
  p.ki = 10;
  p.kd = 0.5;
  p.derivative_filter = 0.001;
  Pid pid(p);
  const double T = 0.001;
  // k = 0: e = 0.1, no derivative kick, integral 0.
  EXPECT_DOUBLE_EQ(pid.step(0, 0.1, 0.0), 2 * 0.1);
  // k = 1: e = 0.2; I = T ki e0 = 0.001; D = kd (0.2 - 0.1) / (Tf + T).
  const double d1 = 0.5 * 0.1 / (0.001 + T);
  EXPECT_NEAR(pid.step(1, 0.2, 0.0), 2 * 0.2 + T * 10 * 0.1 + d1, 1e-12);
}

TEST(PidController, AntiWindupKeepsTheIntegralBoundedAtTheLimit) {
  PidController::Params p;
  p.kp = 10;
  p.ki = 1000;
  p.kd = 0;
  p.torque_limit = 5;
  p.tracking_time = 0.01;
  Pid pid(p);
  for (int64_t k = 0; k < 5000; ++k) EXPECT_EQ(pid.step(k, 1.0, 0.0), 5.0);  // saturated for 5 s
  // With the error reversed, the output leaves the limit within a few tracking times,
  // not after unwinding 5 s of integral (which would take seconds).
  int64_t k = 5000;
  while (pid.step(k, -1.0, 0.0) > -5.0 + 1e-9 && k < 7000) ++k;
  EXPECT_LT(k - 5000, 100) << "steps to swing to the other limit";
}

TEST(PidController, PaperScenarioClosedLoop) {
  const std::string dir = testing::make_temp_dir("pid");
  const RunReport r =
      run_deployment(testing::load_repo_deployment("baseline-pid.yaml"), builtin_components(), RunOptions{dir, {}});
  ASSERT_TRUE(r.outcome.completed()) << r.outcome.message;
  const testing::Recording rec = testing::read_recording(dir + "/recording.csv");
  for (const auto& row : rec.rows) ASSERT_LT(std::fabs(row[rec.column("chi_1")]), row[rec.column("mu")]);
  // The figures of docs/reproduction/README.md, within 5 %.
  EXPECT_NEAR(r.metrics().max_funnel_ratio, 0.955, 0.05 * 0.955);
  EXPECT_NEAR(r.metrics().rms_error_after, 1.816e-3, 0.05 * 1.816e-3);
  EXPECT_NEAR(r.metrics().max_abs_error_after, 9.548e-3, 0.05 * 9.548e-3);
  EXPECT_NEAR(r.metrics().peak_abs_u_m, 94.0, 1.0);
  EXPECT_NEAR(r.metrics().chattering, 334.4, 0.05 * 334.4);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sbw
