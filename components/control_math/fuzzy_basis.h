#pragma once
// Fuzzy basis functions of the paper's FLS (eq. 8-10, section 5).
//
// Five rules q = 1..5 with Gaussian memberships mu_q(x_i) = exp(-(x_i - c_q)^2 / 5),
// centres c = (2, 1, 0, -1, -2), the same for every input x_i. The basis is
// Phi_q(x) = prod_i mu_q(x_i) / sum_q prod_i mu_q(x_i) (eq. 9).
//
// Computed in the log domain and normalised by the largest term, so it never
// underflows to 0/0: for |x| beyond ~2e3 it is exactly one-hot, which is
// why inputs are limited to +-1e6 (the result is bitwise unchanged by that
// limit; it only keeps x*c finite). A NaN input gives NaN (divergence must show).

#include <array>
#include <cstddef>

namespace sbw::control {

constexpr std::size_t kFuzzyRules = 5;
using FuzzyBasis = std::array<double, kFuzzyRules>;

// Phi(x) for the first n entries of x.
FuzzyBasis fuzzy_basis(const double* x, std::size_t n);

// W^T Phi for a weight row of kFuzzyRules entries.
inline double fuzzy_output(const double* w, const FuzzyBasis& phi) {
  double s = 0;
  for (std::size_t q = 0; q < kFuzzyRules; ++q) s += w[q] * phi[q];
  return s;
}

}  // namespace sbw::control
