#include "controller/first_virtual_control.h"

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

namespace sbw {

namespace {

// A value with its time derivative.
using Ad = Eigen::AutoDiffScalar<Eigen::Matrix<double, 1, 1>>;

double value_of(double x) { return x; }
double value_of(const Ad& x) { return x.value(); }

// Eq. (33) for any scalar type; one expression for both controllers.
template <class S>
S alpha_1_of(const control::PpcTransform& ppc, const FirstStepGains& g, const S& chi_1, const S& mu, const S& y_d_dot,
             const S& mu_dot, FirstVirtualControl& out) {
  S r = chi_1 / mu;
  double limited = value_of(r);
  out.inside = ppc.limit_ratio(limited);
  if (!out.inside) r = S(limited);  // a clamp is constant: derivative 0
  S xi, z1, psi;
  ppc.transform(r, mu, xi, z1, psi);
  out.z_1 = value_of(z1);
  out.psi = value_of(psi);
  return -g.c_1 * control::sig_pow(z1, g.exponent) / psi - g.k_psi * psi * z1 + y_d_dot + chi_1 * mu_dot / mu;
}

Ad seeded(double value, double rate) { return Ad(value, Eigen::Matrix<double, 1, 1>(rate)); }

}  // namespace

FirstVirtualControl first_virtual_control(const control::PpcTransform& ppc, const FirstStepGains& gains,
                                          const FirstStepSignals& s) {
  FirstVirtualControl out;
  out.alpha_1 = alpha_1_of(ppc, gains, s.y - s.y_d, s.mu, s.y_d_dot, s.mu_dot, out);
  return out;
}

FirstVirtualControl first_virtual_control_with_rate(const control::PpcTransform& ppc, const FirstStepGains& gains,
                                                    const FirstStepSignals& s, const FirstStepRates& rates) {
  FirstVirtualControl out;
  const Ad chi_1 = seeded(s.y - s.y_d, rates.y_dot - rates.y_d_dot);
  const Ad a = alpha_1_of(ppc, gains, chi_1, seeded(s.mu, rates.mu_dot), seeded(s.y_d_dot, rates.y_d_ddot),
                          seeded(s.mu_dot, rates.mu_ddot), out);
  out.alpha_1 = a.value();
  out.alpha_1_dot = a.derivatives()(0);
  return out;
}

}  // namespace sbw
