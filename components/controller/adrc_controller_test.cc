// The linear ADRC baseline: its ESO estimates a constant disturbance, and the
// closed loop on the paper scenario (figures in docs/reproduction/README.md).
#include "builtin/builtin.h"
#include "controller/adrc_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "test_support/component_harness.h"
#include "test_support/deployments.h"

namespace sbw {
namespace {

TEST(AdrcController, RejectsAConstantDisturbanceOnADoubleIntegrator) {
  // y'' = f + b0 u with f = -7 (unknown to the controller), simulated here.
  AdrcController::Params p;
  testing::ComponentHarness h(std::make_unique<AdrcController>("adrc", p, BuildContext{0, 1'000'000, 1, 10, ""}));
  double y = 0.05, v = 0;
  const double f = -7.0, T = 0.001;
  for (int64_t k = 0; k < 3000; ++k) {
    const double u = testing::step_tracking_controller(h, k, 0.0, y);
    for (int i = 0; i < 10; ++i) {  // plant, fine steps
      v += T / 10 * (f + p.b0 * u);
      y += T / 10 * v;
    }
  }
  EXPECT_NEAR(y, 0.0, 1e-4) << "regulated to the reference despite f";
  const double u = h.output<msg::ActuatorCommand>("command").u_m();
  EXPECT_NEAR(u, -f / p.b0, 0.01 * std::fabs(f / p.b0)) << "the command cancels the estimated disturbance";
}

TEST(AdrcController, PaperScenarioClosedLoop) {
  const std::string dir = testing::make_temp_dir("adrc");
  const RunReport r =
      run_deployment(testing::load_repo_deployment("baseline-adrc.yaml"), builtin_components(), RunOptions{dir, {}});
  ASSERT_TRUE(r.outcome.completed()) << r.outcome.message;
  // The figures of docs/reproduction/README.md, within 5 %.
  EXPECT_EQ(r.metrics().funnel_violations, 0);
  EXPECT_NEAR(r.metrics().max_funnel_ratio, 0.770, 0.05 * 0.770);
  EXPECT_NEAR(r.metrics().rms_error_after, 6.975e-4, 0.05 * 6.975e-4);
  EXPECT_NEAR(r.metrics().max_abs_error_after, 7.789e-3, 0.05 * 7.789e-3);
  EXPECT_NEAR(r.metrics().peak_abs_u_m, 41.22, 0.05 * 41.22);
  EXPECT_NEAR(r.metrics().chattering, 280.3, 0.05 * 280.3);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sbw
