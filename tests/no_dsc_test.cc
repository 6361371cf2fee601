// The controller without dynamic surface control (Table 2's comparison),
// judged along the trajectory it recorded in deployment/paper-no-dsc.yaml:
// - it computes the control law of the DSC controller with omega_2 replaced
//   by alpha_1 and omega_2' by d alpha_1/dt;
// - that derivative is d alpha_1/dt along the observer's dynamics (directional
//   finite differences), and with the plant's true y' the same chain rule
//   reproduces the recorded alpha_1's time differences.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "controller/first_virtual_control.h"
#include "controller/ppc_backstepping_controller.h"
#include "test_support/deployments.h"

namespace sbw {
namespace {

const PpcBacksteppingController::Params& controller_params(const Deployment& d) {
  for (const ComponentSpec& c : d.components)
    if (c.name == "controller")
      return dynamic_cast<const TypedParams<PpcBacksteppingController::Params>&>(*c.params).value;
  throw std::runtime_error("no controller");
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v.at(static_cast<std::size_t>(q * static_cast<double>(v.size() - 1)));
}

// RMS of (omega_2' - central difference of alpha_1) over RMS of the difference, after 1 s:
// how far the derivative a controller used is from what alpha_1 really did.
double rms_ratio_used_to_realised(const testing::Recording& rec) {
  const double T = 0.001;
  const std::size_t alpha = rec.column("alpha_1"), used = rec.column("omega_dot_2");
  double sq_err = 0, sq_fd = 0;
  for (std::size_t k = 1000; k + 1 < rec.rows.size(); ++k) {
    const double fd = (rec.rows[k + 1][alpha] - rec.rows[k - 1][alpha]) / (2 * T);
    sq_err += (rec.rows[k][used] - fd) * (rec.rows[k][used] - fd);
    sq_fd += fd * fd;
  }
  return std::sqrt(sq_err / sq_fd);
}

class WithoutDsc : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { run_ = new testing::FinishedRun(testing::run_to_files("paper-no-dsc.yaml", "nodsc")); }
  static void TearDownTestSuite() {
    std::filesystem::remove_all(run_->dir);
    delete run_;
  }
  static testing::FinishedRun* run_;

  const testing::Recording& rec() const { return run_->recording; }
  double at(std::size_t row, const char* column) const { return rec().rows[row][rec().column(column)]; }
  FirstStepSignals signals(std::size_t k) const {
    return {at(k, "y"), at(k, "y_d"), at(k, "y_d_dot"), at(k, "mu"), at(k, "mu_dot")};
  }
  // The rates of those signals with y' = `y_dot`.
  FirstStepRates rates(std::size_t k, double y_dot) const {
    return {y_dot, at(k, "y_d_dot"), at(k, "y_d_ddot"), at(k, "mu_dot"), at(k, "mu_ddot")};
  }

  const PpcBacksteppingController::Params p_ = controller_params(testing::load_repo_deployment("paper-no-dsc.yaml"));
  const control::PpcTransform ppc_{p_.rho_min, p_.rho_max};
  const FirstStepGains gains_{p_.c[0], p_.k_psi, 2 * p_.p - 1};
};
testing::FinishedRun* WithoutDsc::run_ = nullptr;

TEST_F(WithoutDsc, TheSurfaceIsMeasuredAgainstAlpha1ItselfNoFilter) {
  ASSERT_EQ(p_.virtual_control_derivative, PpcBacksteppingController::Params::Derivative::kExact);
  ASSERT_EQ(rec().rows.size(), 30000u);
  for (std::size_t k = 0; k < rec().rows.size(); ++k) {
    ASSERT_EQ(at(k, "omega_2"), at(k, "alpha_1")) << "row " << k;
    ASSERT_EQ(at(k, "z_2"), at(k, "x_hat_2") - at(k, "alpha_1")) << "row " << k;
    // alpha_1 as recorded is eq. (33) of the recorded signals, bit for bit.
    ASSERT_EQ(at(k, "alpha_1"), first_virtual_control(ppc_, gains_, signals(k)).alpha_1) << "row " << k;
  }
}

TEST_F(WithoutDsc, ItsDerivativeIsDAlpha1DtAlongTheObserverDynamics) {
  // The controller's y' is the observer's x_hat_1' = x_hat_2 + k_1 e_1. A central
  // difference of eq. (33) along all five rates must give the recorded omega_2'.
  const double k1 = p_.observer_gains[0];
  std::size_t worst_row = 0;
  double worst = 0;
  for (std::size_t k = 0; k < rec().rows.size(); ++k) {
    const double y_dot = at(k, "x_hat_2") + k1 * at(k, "e_1");
    const FirstStepSignals s = signals(k);
    const FirstStepRates r = rates(k, y_dot);
    const double h = 1e-7;
    auto moved = [&](double by) {
      return first_virtual_control(ppc_, gains_,
                                   {s.y + by * r.y_dot, s.y_d + by * r.y_d_dot, s.y_d_dot + by * r.y_d_ddot,
                                    s.mu + by * r.mu_dot, s.mu_dot + by * r.mu_ddot})
          .alpha_1;
    };
    const double fd = (moved(h) - moved(-h)) / (2 * h);
    const double recorded = at(k, "omega_dot_2");
    const double err = std::fabs(recorded - fd) / (1 + std::fabs(fd));
    if (err > worst) worst = err, worst_row = k;
  }
  EXPECT_LT(worst, 1e-5) << "at row " << worst_row;
}

TEST_F(WithoutDsc, WithThePlantsTrueRateTheDerivativeMatchesTheRecordedTimeDifferences) {
  // Central differences of the recorded alpha_1 (1 ms apart) against the AD derivative
  // with y' = delta_f' from the plant. The plant's input is held over each step, so
  // alpha_1'' jumps at every sample and a central difference carries an O(T) error
  // there (largest at the fault switches): judged by median and 95th percentile.
  const double T = 0.001;
  std::vector<double> rel_true;
  for (std::size_t k = 1000; k + 1 < rec().rows.size(); ++k) {  // after the first second
    const double fd = (at(k + 1, "alpha_1") - at(k - 1, "alpha_1")) / (2 * T);
    const double exact_true =
        first_virtual_control_with_rate(ppc_, gains_, signals(k), rates(k, at(k, "delta_f_dot"))).alpha_1_dot;
    rel_true.push_back(std::fabs(exact_true - fd) / std::max(std::fabs(fd), 1e-9));
  }
  EXPECT_LT(percentile(rel_true, 0.5), 5e-3) << "measured 1.3e-3";
  EXPECT_LT(percentile(rel_true, 0.95), 1e-2) << "measured 2.9e-3";
}

TEST_F(WithoutDsc, WhatAnOutputFeedbackControllerCanUseIsStillFarCloserThanTheDscFilter) {
  // The controller's y' comes from the observer, and d alpha_1/dy is about -k_psi psi^2
  // ~ -2000 once mu = 0.01: the observer's ~1e-3 rad/s error in y' becomes a large error
  // in d alpha_1/dt. The DSC filter's omega_2' (lag kappa = 20 ms) is further off still.
  // Both quoted in docs/reproduction/README.md.
  const double exact = rms_ratio_used_to_realised(rec());
  testing::FinishedRun dsc = testing::run_to_files("paper.yaml", "dsc_derivative");
  const double filtered = rms_ratio_used_to_realised(dsc.recording);
  std::filesystem::remove_all(dsc.dir);
  EXPECT_NEAR(exact, 0.537, 0.03);
  EXPECT_NEAR(filtered, 0.905, 0.03);
}

TEST_F(WithoutDsc, ClosedLoopStaysInsideTheFunnel) {
  const nlohmann::json& s = run_->summary;
  EXPECT_EQ(s["outcome"], "completed");
  EXPECT_EQ(s["funnel_violations"]["count"], 0);
  // Figures quoted in docs/reproduction/README.md.
  EXPECT_NEAR(s["max_funnel_ratio"].get<double>(), 0.7256, 0.01);
  EXPECT_NEAR(s["tracking_error"]["rms_after_settle"].get<double>(), 2.927e-3, 0.05 * 2.927e-3);
  EXPECT_NEAR(s["tracking_error"]["max_abs_after_settle"].get<double>(), 3.938e-3, 0.05 * 3.938e-3);
  EXPECT_NEAR(s["peak_abs_u_m"].get<double>(), 135.7, 1.0);
}

}  // namespace
}  // namespace sbw
