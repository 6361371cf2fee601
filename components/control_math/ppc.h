#pragma once
// Prescribed performance transform (eq. 12-17), with the typo corrections of
// docs/deviations.md: phi(xi) = (rho_max e^xi - rho_min e^-xi) / (e^xi + e^-xi)
// and psi = 1/(2 mu) * (1/(r + rho_min) + 1/(rho_max - r)), r = chi_1/mu.
//
// Funnel:  -rho_min mu(t) < chi_1(t) < rho_max mu(t).
// The transform is undefined outside the funnel. evaluate() then reports
// `inside = false` and evaluates at the nearest point just inside: the
// caller must count that as a violation, never hide it.

#include <cmath>

namespace sbw::control {

struct PpcResult {
  double ratio = 0;  // r = chi_1 / mu, after limiting to the open interval
  double xi = 0;     // eq. (14)
  double z1 = 0;     // eq. (16)
  double psi = 0;    // eq. (15)
  bool inside = true;
};

class PpcTransform {
 public:
  PpcTransform(double rho_min, double rho_max);

  PpcResult evaluate(double chi_1, double mu) const;

  // Limits r = chi_1/mu to the open interval (-rho_min, rho_max) as evaluate()
  // does; returns false when it had to (a funnel violation).
  bool limit_ratio(double& r) const;

  // xi (14), z_1 (16) and psi (15) from a ratio already inside the interval.
  // A template so that forward-mode AD scalars (Eigen::AutoDiffScalar) give
  // their exact time derivatives; with double it is what evaluate() uses.
  template <class S>
  void transform(const S& r, const S& mu, S& xi, S& z1, S& psi) const {
    using std::log;
    xi = 0.5 * log((r + rho_min_) / (rho_max_ - r));
    z1 = xi - z_offset_;
    psi = 0.5 / mu * (1.0 / (r + rho_min_) + 1.0 / (rho_max_ - r));
  }

  // phi(xi): maps the unconstrained error back into (-rho_min, rho_max).
  double phi(double xi) const;
  // phi^{-1}(r), eq. (14).
  double xi_of_ratio(double r) const;

  double rho_min() const { return rho_min_; }
  double rho_max() const { return rho_max_; }

 private:
  double rho_min_;
  double rho_max_;
  double z_offset_;  // 1/2 ln(rho_min / rho_max), eq. (16)
};

// Sign-preserving power sign(z)|z|^a (the paper's z^(2p-1), p = 0.95).
// At z = 0 it is 0 with derivative 0 for AD scalars: d/dz |z|^a is unbounded
// there (a < 1), a measure-zero event of the finite-time term.
template <class S>
S sig_pow(const S& z, double a) {
  using std::abs;
  using std::pow;
  if (z == 0) return S(0.0);
  const S s = pow(abs(z), a);
  return z < 0 ? S(-s) : s;
}

}  // namespace sbw::control
