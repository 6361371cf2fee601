// The fuzzy observer (eq. 20): its right-hand side as printed, and what the
// 2-state variant estimates in the paper scenario (docs/deviations.md).
#include "builtin/builtin.h"
#include "observer/fuzzy_observer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "control_math/fuzzy_basis.h"
#include "test_support/deployments.h"

namespace sbw {
namespace {

TEST(FuzzyObserver, RightHandSideIsEquation20) {
  std::array<double, 20> w{};
  for (std::size_t i = 0; i < 20; ++i) w[i] = 0.1 * static_cast<double>(i) - 0.7;
  const FuzzyObserverComponent::Vec x{0.2, -0.1, 0.3, 1.2};
  const FuzzyObserverComponent::Vec k{10, 160, 160, 500};
  const double y = 0.25, u = 7.0, h = 20.0 / 5.6;
  const auto dx = FuzzyObserverComponent::derivative(x, 4, k, h, y, u, w);
  const auto phi = control::fuzzy_basis(x.data(), 4);
  const double e1 = y - x[0];
  EXPECT_DOUBLE_EQ(dx[0], x[1] + control::fuzzy_output(&w[0], phi) + 10 * e1);
  EXPECT_DOUBLE_EQ(dx[1], x[2] + control::fuzzy_output(&w[5], phi) + 160 * e1);
  EXPECT_DOUBLE_EQ(dx[2], x[3] + control::fuzzy_output(&w[10], phi) + 160 * e1);
  EXPECT_DOUBLE_EQ(dx[3], h * u + control::fuzzy_output(&w[15], phi) + 500 * e1);
  // Two states: x_hat_2 is driven by the input.
  const auto d2 = FuzzyObserverComponent::derivative(x, 2, {120, 3600}, h, y, u, w);
  const auto phi2 = control::fuzzy_basis(x.data(), 2);
  EXPECT_DOUBLE_EQ(d2[1], h * u + control::fuzzy_output(&w[5], phi2) + 3600 * e1);
}

// Measured: the weights W_hat are driven by the controller's z_2 (eq. 55), not
// by the observer error, so the FLS does not learn the aligning-torque term
// and x_hat_1 lags y by e_1 ~ 0.02 rad; x_hat_2 is then biased by -k_1 e_1,
// while x_hat_2 + k_1 e_1 (= x_hat_1') tracks delta_f_dot closely.
TEST(FuzzyObserver, TwoStateVariantTracksTheSteeringRateUpToTheInnovationTerm) {
  const std::string dir = testing::make_temp_dir("observer");
  run_deployment(testing::load_repo_deployment("paper.yaml", {set_duration(10.0)}), builtin_components(),
                 RunOptions{dir, {}});
  const testing::Recording rec = testing::read_recording(dir + "/recording.csv");
  const std::size_t t = rec.column("t"), d = rec.column("delta_f"), dd = rec.column("delta_f_dot"),
                    x1 = rec.column("x_hat_1"), x2 = rec.column("x_hat_2"), e1 = rec.column("e_1");
  const double k1 = 120.0;
  double worst_angle = 0, worst_rate = 0, worst_corrected_rate = 0, peak_rate = 0;
  for (const auto& row : rec.rows) {
    if (row[t] < 1.0) continue;
    EXPECT_DOUBLE_EQ(row[e1], row[d] - row[x1]) << "noise-free sensor: e_1 = delta_f - x_hat_1";
    worst_angle = std::max(worst_angle, std::fabs(row[x1] - row[d]));
    worst_rate = std::max(worst_rate, std::fabs(row[x2] - row[dd]));
    worst_corrected_rate = std::max(worst_corrected_rate, std::fabs(row[x2] + k1 * row[e1] - row[dd]));
    peak_rate = std::max(peak_rate, std::fabs(row[dd]));
  }
  EXPECT_GT(worst_angle, 0.01);
  EXPECT_LT(worst_angle, 0.025);
  EXPECT_GT(worst_rate, 5 * peak_rate) << "x_hat_2 alone is not an estimate of delta_f_dot";
  EXPECT_LT(worst_corrected_rate, 0.015) << "x_hat_2 + k_1 e_1 is, to about 0.01 rad/s (peak " << peak_rate << ")";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sbw
