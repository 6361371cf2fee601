#pragma once
// The built-in topic types (idl/sbw_topics.idl): one SBW_TOPIC line each,
// naming the payload fields that are recorded and checked for finiteness.
// Field names are unique across these types, so one recording can hold them
// all with plain column names. StateEstimate.n_states is bookkeeping, not a
// signal: not recorded. StepProgress is run control, not a topic of the loop.

#include "runtime/topic_type.h"

SBW_TOPIC(sbw::msg, Reference, y_d, y_d_dot, y_d_ddot, mu, mu_dot, mu_ddot)
SBW_TOPIC(sbw::msg, PlantState, delta_f, beta, yaw_rate, delta_f_dot, tau_motor, tau_align, tau_friction, disturbance)
SBW_TOPIC(sbw::msg, Measurement, y)
SBW_TOPIC(sbw::msg, StateEstimate, x_hat, e_1)
SBW_TOPIC(sbw::msg, ActuatorCommand, u_m)
SBW_TOPIC(sbw::msg, ControllerDiagnostics, z, alpha, omega, omega_dot, psi, varpi_hat, r_hat, funnel_violation)
SBW_TOPIC(sbw::msg, FuzzyWeights, w_hat)
SBW_TOPIC(sbw::msg, Actuation, u, eta, u_k)
SBW_TOPIC(sbw::msg, Tracking, chi_1)
