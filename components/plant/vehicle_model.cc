#include "plant/vehicle_model.h"

#include <cmath>

namespace sbw::plant {

double self_aligning_torque(const VehicleParams& p, const State& x) {
  return p.c_f * (p.t_m + p.t_p) * (x[kDelta] - x[kBeta] - p.l_f * x[kYawRate] / p.v_x());
}

double friction_torque(const VehicleParams& p, double delta_dot) {
  if (delta_dot > 0) return p.f_s;
  if (delta_dot < 0) return -p.f_s;
  return 0.0;
}

State derivative(const VehicleParams& p, const State& x, double tau_sm, double disturbance) {
  const double vx = p.v_x();
  const double cf = p.c_f * std::cos(x[kDelta]);  // Cf cos(delta_f)
  const double d = x[kDelta], beta = x[kBeta], r = x[kYawRate];
  State dx;
  dx[kDelta] = x[kDeltaDot];
  dx[kBeta] = cf / (p.m * vx) * d - (cf + p.c_r) / (p.m * vx) * beta -
              ((p.l_f * cf - p.l_r * p.c_r) / (p.m * vx * vx) + 1.0) * r;
  dx[kYawRate] = p.l_f * cf / p.i_z * d - (p.l_f * cf - p.l_r * p.c_r) / p.i_z * beta -
                 (p.l_f * p.l_f * cf + p.l_r * p.l_r * p.c_r) / (p.i_z * vx) * r;
  dx[kDeltaDot] = (-self_aligning_torque(p, x) - p.ratio * p.ratio * p.b_sm * x[kDeltaDot] -
                   friction_torque(p, x[kDeltaDot]) + p.ratio * tau_sm) /
                      p.j_eq() +
                  disturbance;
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
