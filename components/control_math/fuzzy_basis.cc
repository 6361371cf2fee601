#include "control_math/fuzzy_basis.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sbw::control {

namespace {
// Centres c_q = (2, 1, 0, -1, -2), q = 1..5, as in section 5 (used in closed form below).
constexpr double kWidth = 5.0;       // mu(x) = exp(-(x-c)^2 / kWidth)
constexpr double kInputLimit = 1e6;  // basis is exactly one-hot long before this
}  // namespace

FuzzyBasis fuzzy_basis(const double* x, std::size_t n) {
  // log prod_i mu_q(x_i) = -sum_i x_i^2/w + (2 c_q S - n c_q^2)/w,  S = sum_i x_i.
  // The first term is common to all rules and cancels in the normalisation,
  // so Phi depends on S and n only: Phi_q ~ exp(a c_q) F^(c_q^2), a = 2S/w,
  // F = exp(-n/w). Scaled by the largest exp(a c_q) = exp(2|a|), every term is
  // r^(2 - s c_q) F^(c_q^2) with r = exp(-|a|) <= 1, s = sign(a): one exp, no
  // overflow, and the largest term is F^4 > 0, so the sum never vanishes.
  double sum_x = 0;
  for (std::size_t i = 0; i < n; ++i) sum_x += std::clamp(x[i], -kInputLimit, kInputLimit);
  FuzzyBasis phi{};
  if (std::isnan(sum_x)) {
    phi.fill(std::numeric_limits<double>::quiet_NaN());
    return phi;
  }
  const double a = 2.0 * sum_x / kWidth;
  const double r = std::exp(-std::fabs(a));
  const double f1 = std::exp(-static_cast<double>(n) / kWidth);  // F^(1^2)
  const double f4 = f1 * f1 * f1 * f1;                           // F^(2^2)
  const double r2 = r * r;
  // Terms for c = 2, 1, 0, -1, -2 when a >= 0 (mirrored when a < 0).
  const double t[kFuzzyRules] = {f4, r * f1, r2, r2 * r * f1, r2 * r2 * f4};
  const double sum = t[0] + t[1] + t[2] + t[3] + t[4];
  for (std::size_t q = 0; q < kFuzzyRules; ++q) phi[a >= 0 ? q : kFuzzyRules - 1 - q] = t[q] / sum;
  return phi;
}

}  // namespace sbw::control
