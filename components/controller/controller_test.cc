// The controller alone: eq. (26) initialisation, the first command of the
// published design, and the no-FTC switch.
#include "controller/ppc_backstepping_controller.h"

#include <gtest/gtest.h>

#include <cmath>

#include "control_math/ppc.h"
#include "test_support/component_harness.h"

namespace sbw {
namespace {

msg::Reference paper_reference_at_zero() {
  msg::Reference r;
  r.y_d(0.0);
  r.y_d_dot(0.16);  // 0.4 * 0.4
  r.mu(0.3);
  r.mu_dot(-0.145);  // -0.5 * 0.29
  return r;
}

struct Fed {
  testing::ComponentHarness h;
  explicit Fed(const PpcBacksteppingController::Params& p)
      : h(std::make_unique<PpcBacksteppingController>("ctl", p, BuildContext{0, 1'000'000, 1, 10, ""})) {}
  // The diagnostics of step k (z, alpha, omega, varpi_hat, r_hat, funnel flag); u_m() its command.
  const msg::ControllerDiagnostics& step(int64_t k, double y, std::array<double, 4> x_hat) {
    msg::Measurement m;
    m.y(y);
    msg::StateEstimate e;
    e.x_hat(x_hat);
    h.feed("reference", k, paper_reference_at_zero());
    h.feed("measurement", k, m);
    h.feed("estimate", k, e);
    EXPECT_TRUE(h.step(k).is_ok());
    return h.output<msg::ControllerDiagnostics>("diagnostics");
  }
  double u_m() { return h.output<msg::ActuatorCommand>("command").u_m(); }
};

PpcBacksteppingController::Params published() {
  PpcBacksteppingController::Params p;
  p.design = PpcBacksteppingController::Params::Design::kPublished;
  p.observer_gains = {10, 160, 160, 500};
  p.c = {100, 50, 60, 70};
  p.kappa = {0.1, 0.1, 0.1};
  p.k_psi = 2.5;
  p.gamma = {1, 1, 1, 1};
  p.sigma = {1, 1, 1, 1};
  return p;
}

TEST(Controller, FiltersStartAtTheVirtualControlsEq26) {
  for (const auto& params : {PpcBacksteppingController::Params{}, published()}) {
    Fed f(params);
    const auto& c = f.step(0, 0.1, {0, 0, 0, 0});
    const std::size_t n = params.order();
    for (std::size_t i = 1; i < n; ++i) {
      EXPECT_EQ(c.omega()[i], c.alpha()[i - 1]) << "omega_" << i + 1 << "(0) = alpha_" << i << "(0)";
      EXPECT_EQ(c.z()[i], 0.0 - c.alpha()[i - 1]) << "z_i = x_hat_i - omega_i";
    }
  }
}

TEST(Controller, PublishedDesignFirstCommandByHand) {
  // alpha_1(0) by eq. (33) with W_hat = 0: chi = 0.1, mu = 0.3, r = 1/3.
  const control::PpcTransform ppc(1, 1);
  const auto t = ppc.evaluate(0.1, 0.3);
  const double a1 = -100 * std::pow(t.z1, 0.9) / t.psi - 2.5 * t.psi * t.z1 + 0.16 + 0.1 * -0.145 / 0.3;
  Fed f(published());
  const auto& c = f.step(0, 0.1, {0, 0, 0, 0});
  EXPECT_NEAR(c.alpha()[0], a1, 1e-12);
  // z_2 = -alpha_1; alpha_2 = -50 sig(z_2) - k_2 e_1 - 3 z_2 (omega_2' = 0 at k = 0), and so on.
  const double e1 = 0.1;
  const double a2 = -50 * control::sig_pow(-a1, 0.9) - 160 * e1 - 3 * -a1;
  EXPECT_NEAR(c.alpha()[1], a2, 1e-9);
  const double a3 = -60 * control::sig_pow(-a2, 0.9) - 160 * e1 - 3 * -a2;
  EXPECT_NEAR(c.alpha()[2], a3, 1e-7);
  const double a4 = 70 * control::sig_pow(-a3, 0.9) + 500 * e1 + -a3;  // r_hat(0) = 0
  EXPECT_NEAR(f.u_m(), -a4, 1e-6 * std::fabs(a4));
  EXPECT_NEAR(f.u_m(), -5.39e5, 0.01e5) << "documented in docs/deviations.md";
}

TEST(Controller, WithoutFaultCompensationTheEstimatesStayFixed) {
  PpcBacksteppingController::Params p;
  p.fault_compensation = false;
  Fed f(p);
  for (int64_t k = 0; k < 50; ++k) {
    const auto& c = f.step(k, 0.1, {0.05, 0.3, 0, 0});
    EXPECT_EQ(c.varpi_hat(), 1.0);
    EXPECT_EQ(c.r_hat(), 0.0);
  }
  PpcBacksteppingController::Params q;
  Fed g(q);
  double r_hat = 0;
  for (int64_t k = 0; k < 50; ++k) r_hat = g.step(k, 0.1, {0.05, 0.3, 0, 0}).r_hat();
  EXPECT_NE(r_hat, 0.0) << "with compensation, r_hat adapts (eq. 59)";
}

TEST(Controller, FunnelExitIsFlaggedInTheDiagnostics) {
  Fed f(PpcBacksteppingController::Params{});
  EXPECT_FALSE(f.step(0, 0.1, {0.1, 0, 0, 0}).funnel_violation());
  EXPECT_TRUE(f.step(1, 0.35, {0.35, 0, 0, 0}).funnel_violation()) << "|chi_1| = 0.35 > mu = 0.3";
}

}  // namespace
}  // namespace sbw
