#include "plant/vehicle_model.h"

#include <cmath>
#include <vector>

namespace sbw::plant {

double self_aligning_torque(const VehicleParams& p, const State& x) {
  return p.c_f * (p.t_m + p.t_p) * (x[kDelta] - x[kBeta] - p.l_f * x[kYawRate] / p.v_x());
}

double friction_torque(const VehicleParams& p, double delta_dot) {
  if (delta_dot > 0) return p.f_s;
  if (delta_dot < 0) return -p.f_s;
  return 0.0;
}

Coefficients::Coefficients(const VehicleParams& p)
    : c_f(p.c_f),
      inv_m_vx(1.0 / (p.m * p.v_x())),
      c_r(p.c_r),
      l_f(p.l_f),
      l_r_c_r(p.l_r * p.c_r),
      inv_m_vx2(1.0 / (p.m * p.v_x() * p.v_x())),
      inv_i_z(1.0 / p.i_z),
      l_f2(p.l_f * p.l_f),
      l_r2_c_r(p.l_r * p.l_r * p.c_r),
      inv_i_z_vx(1.0 / (p.i_z * p.v_x())),
      k_align(p.c_f * (p.t_m + p.t_p)),
      l_f_over_vx(p.l_f / p.v_x()),
      damping(p.ratio * p.ratio * p.b_sm),
      f_s(p.f_s),
      ratio(p.ratio),
      inv_j_eq(1.0 / p.j_eq()) {}

State derivative(const Coefficients& k, const State& x, double tau_sm, double disturbance) {
  return derivative(k, x, std::cos(x[kDelta]), tau_sm, disturbance);
}

State derivative(const Coefficients& k, const State& x, double cos_delta, double tau_sm, double disturbance) {
  const double cf = k.c_f * cos_delta;  // Cf cos(delta_f)
  const double d = x[kDelta], beta = x[kBeta], r = x[kYawRate], dd = x[kDeltaDot];
  const double lf_cf = k.l_f * cf;
  const double tau_a = k.k_align * (d - beta - k.l_f_over_vx * r);  // eq. (3)
  const double tau_f = dd > 0 ? k.f_s : (dd < 0 ? -k.f_s : 0.0);    // Coulomb friction
  State dx;
  dx[kDelta] = dd;
  dx[kBeta] = (cf * d - (cf + k.c_r) * beta) * k.inv_m_vx - ((lf_cf - k.l_r_c_r) * k.inv_m_vx2 + 1.0) * r;
  dx[kYawRate] = (lf_cf * d - (lf_cf - k.l_r_c_r) * beta) * k.inv_i_z - (k.l_f2 * cf + k.l_r2_c_r) * k.inv_i_z_vx * r;
  dx[kDeltaDot] = (-tau_a - k.damping * dd - tau_f + k.ratio * tau_sm) * k.inv_j_eq + disturbance;
  return dx;
}

std::array<double, 2> lateral_steady_state(const VehicleParams& p, double delta_f) {
  // Textbook closed form of the linear bicycle model (front stiffness Cf cos(delta)):
  //   r_ss = Vx delta / (L + K Vx^2),  K = m (lr Cr - lf Cf) / (L Cf Cr)
  //   beta_ss = (lr - lf m Vx^2 / (L Cr)) r_ss / Vx
  const double vx = p.v_x();
  const double cf = p.c_f * std::cos(delta_f);
  const double L = p.l_f + p.l_r;
  const double K = p.m * (p.l_r * p.c_r - p.l_f * cf) / (L * cf * p.c_r);
  const double r = vx * delta_f / (L + K * vx * vx);
  const double beta = (p.l_r - p.l_f * p.m * vx * vx / (L * p.c_r)) * r / vx;
  return {beta, r};
}

}  // namespace sbw::plant
