#include "control_math/fuzzy_basis.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sbw::control {

namespace {
constexpr std::array<double, kFuzzyRules> kCentres = {2.0, 1.0, 0.0, -1.0, -2.0};
constexpr double kWidth = 5.0;         // mu(x) = exp(-(x-c)^2 / kWidth)
constexpr double kInputLimit = 1e6;   // basis is exactly one-hot long before this
}  // namespace

FuzzyBasis fuzzy_basis(const double* x, std::size_t n) {
  // log prod_i mu_q(x_i) = -sum_i (x_i - c_q)^2 / w = -sum_i x_i^2/w + sum_i (2 x_i c_q - c_q^2)/w.
  // The first sum is common to all rules and cancels in the normalisation.
  FuzzyBasis log_m{};
  bool nan_input = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isnan(x[i])) nan_input = true;
    double xi = std::clamp(x[i], -kInputLimit, kInputLimit);
    for (std::size_t q = 0; q < kFuzzyRules; ++q) log_m[q] += (2.0 * xi * kCentres[q] - kCentres[q] * kCentres[q]) / kWidth;
  }
  FuzzyBasis phi{};
  if (nan_input) {
    phi.fill(std::numeric_limits<double>::quiet_NaN());
    return phi;
  }
  double top = *std::max_element(log_m.begin(), log_m.end());
  double sum = 0;
  for (std::size_t q = 0; q < kFuzzyRules; ++q) {
    phi[q] = std::exp(log_m[q] - top);
    sum += phi[q];
  }
  for (double& p : phi) p /= sum;  // sum >= 1: the largest term is exp(0)
  return phi;
}

}  // namespace sbw::control
