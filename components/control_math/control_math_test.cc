// Fuzzy basis (eq. 9), PPC transform (eq. 13-17), sign-preserving power.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "control_math/fuzzy_basis.h"
#include "control_math/ppc.h"

namespace sbw::control {
namespace {

// Direct evaluation of eq. (9) with the section-5 memberships.
FuzzyBasis naive_basis(const double* x, std::size_t n) {
  const double c[5] = {2, 1, 0, -1, -2};
  FuzzyBasis m{};
  double sum = 0;
  for (int q = 0; q < 5; ++q) {
    m[q] = 1;
    for (std::size_t i = 0; i < n; ++i) m[q] *= std::exp(-(x[i] - c[q]) * (x[i] - c[q]) / 5.0);
    sum += m[q];
  }
  for (double& v : m) v /= sum;
  return m;
}

TEST(FuzzyBasis, MatchesTheDefinitionAndIsAPartitionOfUnity) {
  const double samples[][4] = {{0, 0, 0, 0}, {0.1, -0.2, 0.3, 1.5}, {2, 2, 2, 2}, {-3, 1, 0.5, -0.25}, {5, -5, 7, 1}};
  for (const auto& x : samples) {
    for (std::size_t n = 1; n <= 4; ++n) {
      const FuzzyBasis phi = fuzzy_basis(x, n);
      const FuzzyBasis ref = naive_basis(x, n);
      double sum = 0;
      for (int q = 0; q < 5; ++q) {
        EXPECT_NEAR(phi[q], ref[q], 1e-14) << "q = " << q << ", n = " << n;
        EXPECT_GE(phi[q], 0.0);
        sum += phi[q];
      }
      EXPECT_NEAR(sum, 1.0, 1e-15);
    }
  }
}

TEST(FuzzyBasis, HugeInputsGiveAOneHotBasisNotNaN) {
  // The naive product underflows to 0/0 here.
  const double big = 1e300, inf = std::numeric_limits<double>::infinity();
  const double cases[][2] = {{big, big}, {-big, 3}, {inf, 0}, {-inf, -inf}, {1e4, 1e4}};
  for (const auto& x : cases) {
    const FuzzyBasis phi = fuzzy_basis(x, 2);
    double sum = 0;
    for (double p : phi) {
      EXPECT_TRUE(std::isfinite(p));
      sum += p;
    }
    EXPECT_DOUBLE_EQ(sum, 1.0);
    const bool positive = x[0] + x[1] > 0;
    EXPECT_EQ(phi[positive ? 0 : 4], 1.0) << "all weight on the outermost rule";
  }
  EXPECT_TRUE(std::isnan(naive_basis(cases[0], 2)[0])) << "the naive basis really does fail here";
}

TEST(FuzzyBasis, NaNInputPropagates) {
  const double x[2] = {std::nan(""), 0};
  EXPECT_TRUE(std::isnan(fuzzy_basis(x, 2)[0])) << "a diverged estimate must not be hidden";
}

TEST(Ppc, RoundTripThroughPhi) {
  for (auto [rmin, rmax] : {std::pair{1.0, 1.0}, std::pair{0.5, 2.0}, std::pair{3.0, 0.2}}) {
    const PpcTransform ppc(rmin, rmax);
    for (double xi : {-8.0, -1.0, -0.1, 0.0, 0.3, 2.0, 9.0}) {
      const double r = ppc.phi(xi);
      EXPECT_GT(r, -rmin);
      EXPECT_LT(r, rmax);
      EXPECT_NEAR(ppc.xi_of_ratio(r), xi, 1e-6 * (1 + std::fabs(xi)));
    }
    // z_1 = 0 exactly at zero tracking error (eq. 16).
    EXPECT_NEAR(ppc.evaluate(0.0, 0.3).z1, 0.0, 1e-15);
  }
}

TEST(Ppc, PsiIsTheDerivativeOfXiWithRespectToChi) {
  // eq. (15) with mu fixed: d xi / d chi_1 = psi.
  for (auto [rmin, rmax] : {std::pair{1.0, 1.0}, std::pair{0.5, 2.0}}) {
    const PpcTransform ppc(rmin, rmax);
    const double mu = 0.07;
    for (double fraction : {-0.85, -0.01, 0.0, 0.3, 0.93}) {  // of the funnel half-width on that side
      const double chi = fraction * (fraction < 0 ? rmin : rmax) * mu;
      const double h = 1e-7;
      const double fd = (ppc.evaluate(chi + h, mu).xi - ppc.evaluate(chi - h, mu).xi) / (2 * h);
      EXPECT_NEAR(ppc.evaluate(chi, mu).psi, fd, 1e-5 * fd) << "chi = " << chi;
    }
  }
}

TEST(Ppc, LeavingTheFunnelIsReportedNotHidden) {
  const PpcTransform ppc(1.0, 1.0);
  EXPECT_TRUE(ppc.evaluate(0.29, 0.3).inside);
  for (double chi : {0.3, 0.31, -0.3, -5.0}) {
    const PpcResult r = ppc.evaluate(chi, 0.3);
    EXPECT_FALSE(r.inside) << chi;
    EXPECT_TRUE(std::isfinite(r.z1));
    EXPECT_TRUE(std::isfinite(r.psi));
  }
  EXPECT_TRUE(std::isnan(ppc.evaluate(std::nan(""), 0.3).z1));
}

TEST(SigPow, PreservesSignAndMagnitude) {
  EXPECT_DOUBLE_EQ(sig_pow(4.0, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(sig_pow(-4.0, 0.5), -2.0);
  EXPECT_EQ(sig_pow(0.0, 0.9), 0.0);
  EXPECT_DOUBLE_EQ(sig_pow(-0.5, 0.9), -std::pow(0.5, 0.9));
  EXPECT_FALSE(std::isnan(sig_pow(-2.0, 0.9))) << "plain pow of a negative base is NaN";
}

}  // namespace
}  // namespace sbw::control
