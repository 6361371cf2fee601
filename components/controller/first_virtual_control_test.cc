// alpha_1 (eq. 33) and its exact time derivative by forward-mode AD: each
// partial derivative against a central finite difference, the values against
// the DSC controller's, the funnel clamp and z_1 = 0.
#include "controller/first_virtual_control.h"

#include <gtest/gtest.h>

#include <cmath>

#include "controller/ppc_backstepping_controller.h"

namespace sbw {
namespace {

const control::PpcTransform kPpc(1.0, 1.0);
const FirstStepGains kGains{10.0, 0.05, 0.9};  // deployment/paper-no-dsc.yaml: c_1, k_psi, 2p - 1

// A point of the paper scenario inside the funnel (r = chi_1/mu = 0.4).
FirstStepSignals inside_point() { return {0.1 + 0.4 * 0.05, 0.1, 0.15, 0.05, -0.02}; }

// alpha_1 with signal number `which` (0 = y, 1 = y_d, 2 = y_d', 3 = mu, 4 = mu') moved by `by`.
double alpha_1_moved(FirstStepSignals s, int which, double by) {
  double* fields[] = {&s.y, &s.y_d, &s.y_d_dot, &s.mu, &s.mu_dot};
  *fields[which] += by;
  return first_virtual_control(kPpc, kGains, s).alpha_1;
}

// The rates with only signal `which` moving at unit speed.
FirstStepRates unit_rate(int which) {
  FirstStepRates r;
  double* fields[] = {&r.y_dot, &r.y_d_dot, &r.y_d_ddot, &r.mu_dot, &r.mu_ddot};
  *fields[which] = 1.0;
  return r;
}

TEST(FirstVirtualControl, EachPartialDerivativeMatchesACentralDifference) {
  const char* names[] = {"y", "y_d", "y_d'", "mu", "mu'"};
  for (const FirstStepSignals& s : {inside_point(), FirstStepSignals{-0.05, 0.02, -0.1, 0.3, -0.145}}) {
    for (int which = 0; which < 5; ++which) {
      const double h = 1e-7;
      const double fd = (alpha_1_moved(s, which, h) - alpha_1_moved(s, which, -h)) / (2 * h);
      const double ad = first_virtual_control_with_rate(kPpc, kGains, s, unit_rate(which)).alpha_1_dot;
      EXPECT_NEAR(ad, fd, 1e-6 * (1 + std::fabs(fd))) << "d alpha_1 / d " << names[which];
    }
  }
}

TEST(FirstVirtualControl, TimeDerivativeAlongASmoothPathMatchesFiniteDifferences) {
  // y_d = 0.4 sin(0.4 t), mu = 0.29 e^{-0.5 t} + 0.01, y = y_d + mu (0.3 + 0.2 sin 7t): inside, z_1 > 0.
  auto signals = [](double t) {
    const double mu = 0.29 * std::exp(-0.5 * t) + 0.01, mu_dot = -0.145 * std::exp(-0.5 * t);
    const double y_d = 0.4 * std::sin(0.4 * t), y_d_dot = 0.16 * std::cos(0.4 * t);
    const double g = 0.3 + 0.2 * std::sin(7 * t);
    return FirstStepSignals{y_d + mu * g, y_d, y_d_dot, mu, mu_dot};
  };
  auto rates = [](double t) {
    const double mu = 0.29 * std::exp(-0.5 * t) + 0.01, mu_dot = -0.145 * std::exp(-0.5 * t);
    const double y_d_dot = 0.16 * std::cos(0.4 * t);
    const double g = 0.3 + 0.2 * std::sin(7 * t), g_dot = 1.4 * std::cos(7 * t);
    return FirstStepRates{y_d_dot + mu_dot * g + mu * g_dot, y_d_dot, -0.064 * std::sin(0.4 * t), mu_dot,
                          0.0725 * std::exp(-0.5 * t)};
  };
  for (double t = 0.0; t < 6.0; t += 0.013) {
    const double h = 1e-6;
    const double fd = (first_virtual_control(kPpc, kGains, signals(t + h)).alpha_1 -
                       first_virtual_control(kPpc, kGains, signals(t - h)).alpha_1) /
                      (2 * h);
    const FirstVirtualControl ad = first_virtual_control_with_rate(kPpc, kGains, signals(t), rates(t));
    ASSERT_TRUE(ad.inside);
    ASSERT_NEAR(ad.alpha_1_dot, fd, 1e-5 * (1 + std::fabs(fd))) << "t = " << t;
  }
}

TEST(FirstVirtualControl, ValuesAreBitIdenticalToTheDscControllersAlpha1) {
  for (double y = -0.2; y < 0.2; y += 0.0137) {
    const FirstStepSignals s{y, 0.01, 0.1, 0.25, -0.1};
    const FirstVirtualControl plain = first_virtual_control(kPpc, kGains, s);
    const FirstVirtualControl rated = first_virtual_control_with_rate(kPpc, kGains, s, unit_rate(0));
    EXPECT_EQ(plain.alpha_1, rated.alpha_1);
    EXPECT_EQ(plain.z_1, rated.z_1);
    EXPECT_EQ(plain.psi, rated.psi);
    // And both are the PPC transform's z_1 and psi.
    const control::PpcResult t = kPpc.evaluate(s.y - s.y_d, s.mu);
    EXPECT_EQ(plain.z_1, t.z1);
    EXPECT_EQ(plain.psi, t.psi);
  }
}

TEST(FirstVirtualControl, OutsideTheFunnelTheClampedRatioDoesNotMove) {
  // chi_1 = 2 mu: clamped. Only the explicit chi_1 mu'/mu term still depends on y.
  const FirstStepSignals s{0.6, 0.0, 0.0, 0.3, -0.1};
  const FirstVirtualControl still = first_virtual_control_with_rate(kPpc, kGains, s, FirstStepRates{});
  const FirstVirtualControl moving = first_virtual_control_with_rate(kPpc, kGains, s, unit_rate(0));
  EXPECT_FALSE(moving.inside);
  EXPECT_TRUE(std::isfinite(moving.alpha_1_dot));
  EXPECT_DOUBLE_EQ(moving.alpha_1_dot - still.alpha_1_dot, -0.1 / 0.3);
}

TEST(FirstVirtualControl, AtZeroErrorTheFiniteTimeTermContributesNoDerivative) {
  // chi_1 = 0 gives z_1 = 0 exactly: d sig(z_1)/dz_1 is unbounded there; AD gives 0 for it, not NaN.
  const FirstStepSignals s{0.1, 0.1, 0.16, 0.3, -0.145};
  const FirstVirtualControl f = first_virtual_control_with_rate(kPpc, kGains, s, unit_rate(0));
  ASSERT_EQ(f.z_1, 0.0);
  // The rest: d/dy of (-k_psi psi z_1 + chi_1 mu'/mu) = -k_psi psi^2 + mu'/mu at chi_1 = 0.
  EXPECT_NEAR(f.alpha_1_dot, -0.05 * f.psi * f.psi + -0.145 / 0.3, 1e-12);
}

TEST(FirstVirtualControl, ExactDerivativesAreRefusedForThePublishedDesign) {
  PpcBacksteppingController::Params p;
  p.design = PpcBacksteppingController::Params::Design::kPublished;
  p.virtual_control_derivative = PpcBacksteppingController::Params::Derivative::kExact;
  p.observer_gains = {10, 160, 160, 500};
  p.c = {100, 50, 60, 70};
  p.kappa = {0.1, 0.1, 0.1};
  p.gamma = {1, 1, 1, 1};
  p.sigma = {1, 1, 1, 1};
  try {
    p.validate(ConfigLocation{"deployment/x.yaml", "components.controller.params", 12, "", nullptr});
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "deployment/x.yaml:12: components.controller.params: virtual_control_derivative: exact is implemented "
              "for design 'relative_degree_2' only");
  }
}

}  // namespace
}  // namespace sbw
