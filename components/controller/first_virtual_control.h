#pragma once
// The first virtual control alpha_1 (eq. 33) and, for the controller without
// dynamic surface control (Table 2), its exact time derivative by forward-mode
// automatic differentiation (Eigen's AutoDiffScalar, one direction: time).
//
//   chi_1 = y - y_d,  z_1, psi from the PPC transform (eq. 13-17)
//   alpha_1 = -c_1 sig(z_1)/psi - k_psi psi z_1 + y_d' + chi_1 mu'/mu          (33 without W_1)
//
// alpha_1 depends on time only through s = (y, y_d, y_d', mu, mu'), so
//   d alpha_1/dt = sum_s (d alpha_1/d s) s',   s' = (y', y_d', y_d'', mu', mu'').
// y' is not measured (output feedback): the controller passes the observer's
// x_hat_1' = x_hat_2 + k_1 e_1 (eq. 20 with f_1 = 0); tests also pass the true
// delta_f' to check the derivative against finite differences.
// Outside the funnel the ratio chi_1/mu is clamped as in PpcTransform::evaluate
// and the clamped ratio has derivative 0.

#include "control_math/ppc.h"

namespace sbw {

// The signals alpha_1 is a function of.
struct FirstStepSignals {
  double y = 0, y_d = 0, y_d_dot = 0, mu = 0, mu_dot = 0;
};
// Their time derivatives, in the same order.
struct FirstStepRates {
  double y_dot = 0, y_d_dot = 0, y_d_ddot = 0, mu_dot = 0, mu_ddot = 0;
};
struct FirstStepGains {
  double c_1 = 0, k_psi = 0, exponent = 0;  // exponent = 2p - 1
};
struct FirstVirtualControl {
  double alpha_1 = 0;
  double alpha_1_dot = 0;  // 0 unless computed with rates
  double z_1 = 0;
  double psi = 0;
  bool inside = true;  // false: the funnel was left, the transform clamped
};

// alpha_1 alone (the DSC controller filters it instead of differentiating).
FirstVirtualControl first_virtual_control(const control::PpcTransform& ppc, const FirstStepGains& gains,
                                          const FirstStepSignals& s);

// alpha_1 and d alpha_1/dt. alpha_1, z_1, psi are bit-identical to the above.
FirstVirtualControl first_virtual_control_with_rate(const control::PpcTransform& ppc, const FirstStepGains& gains,
                                                    const FirstStepSignals& s, const FirstStepRates& rates);

}  // namespace sbw
