#pragma once
// The steer-by-wire vehicle (SBWV) model: SBW actuator (eq. 1) + 2-DOF
// single-track vehicle (eq. 2) + self-aligning torque (eq. 3), combined in
// eq. (4). Parameters of Table 1.
//
// State x = [delta_f, beta, yaw_rate, delta_f_dot] (the paper's x1..x4):
//   beta'     = Cf cos(d)/(m Vx) d - (Cf cos(d) + Cr)/(m Vx) beta
//               - ((lf Cf cos(d) - lr Cr)/(m Vx^2) + 1) r
//   r'        = lf Cf cos(d)/Iz d - (lf Cf cos(d) - lr Cr)/Iz beta
//               - (lf^2 Cf cos(d) + lr^2 Cr)/(Iz Vx) r
//   delta_f'' = (-tau_a - mu^2 Bsm delta_f' - tau_f + mu tau_sm)/J_eq + d(t)
//   tau_a     = Cf (tm + tp)(delta_f - beta - lf r / Vx)            (eq. 3)
//   tau_f     = Fs sign(delta_f')  (Coulomb friction, see docs/deviations.md)
//   J_eq      = J_fw + mu^2 J_sm
// d(t) is the disturbance of eq. (5) in rad/s^2 (mu tau_d / J_eq).

#include <array>

#include "runtime/config.h"

namespace sbw::plant {

struct VehicleParams {
  double m = 2000;       // vehicle mass [kg]
  double v_x_kmh = 30;   // longitudinal speed [km/h]
  double b_sm = 0.018;   // motor viscous friction [N m s/rad]
  double i_z = 1560;     // yaw moment of inertia [kg m^2]
  double l_f = 1.0151;   // CG to front axle [m]
  double l_r = 1.8951;   // CG to rear axle [m]
  double t_m = 0.016;    // mechanical trail [m]
  double t_p = 0.028;    // pneumatic trail [m]
  double c_f = 30000;    // front cornering stiffness [N/rad]
  double c_r = 30000;    // rear cornering stiffness [N/rad]
  double j_fw = 3.8;     // front wheel inertia [kg m^2]
  double j_sm = 0.0045;  // motor inertia [kg m^2]
  double ratio = 20;     // mu: motor shaft angle / front wheel angle
  double f_s = 5;        // Coulomb friction torque [N m]

  template <class V>
  void visit(V& v) {
    v("m", m, positive());
    v("v_x_kmh", v_x_kmh, positive());
    v("b_sm", b_sm, non_negative());
    v("i_z", i_z, positive());
    v("l_f", l_f, positive());
    v("l_r", l_r, positive());
    v("t_m", t_m, non_negative());
    v("t_p", t_p, non_negative());
    v("c_f", c_f, positive());
    v("c_r", c_r, positive());
    v("j_fw", j_fw, positive());
    v("j_sm", j_sm, non_negative());
    v("ratio", ratio, positive());
    v("f_s", f_s, non_negative());
  }

  double v_x() const { return v_x_kmh / 3.6; }
  double j_eq() const { return j_fw + ratio * ratio * j_sm; }
  double h_bar() const { return ratio / j_eq(); }  // known control gain of eq. (5)
};

// Every parameter combination of eq. (4), computed once: the derivative is
// evaluated 40 times per control step and should not divide.
struct Coefficients {
  explicit Coefficients(const VehicleParams& p);
  double c_f, inv_m_vx, c_r, l_f, l_r_c_r, inv_m_vx2, inv_i_z, l_f2, l_r2_c_r, inv_i_z_vx;
  double k_align, l_f_over_vx, damping, f_s, ratio, inv_j_eq;
};

using State = std::array<double, 4>;  // delta_f, beta, yaw_rate, delta_f_dot
enum StateIndex { kDelta = 0, kBeta = 1, kYawRate = 2, kDeltaDot = 3 };

double self_aligning_torque(const VehicleParams& p, const State& x);  // tau_a, eq. (3)
double friction_torque(const VehicleParams& p, double delta_dot);     // tau_f,fw

// dx/dt for motor torque tau_sm [N m] and disturbance d [rad/s^2] (eq. 4).
State derivative(const Coefficients& c, const State& x, double tau_sm, double disturbance);
// The same with cos(delta_f) given (the plant's integrator computes it with CosineNear).
State derivative(const Coefficients& c, const State& x, double cos_delta, double tau_sm, double disturbance);

// Steady state of the lateral dynamics (beta, r) for a fixed steering angle:
// the linear single-track model with front stiffness Cf cos(delta).
std::array<double, 2> lateral_steady_state(const VehicleParams& p, double delta_f);

}  // namespace sbw::plant
