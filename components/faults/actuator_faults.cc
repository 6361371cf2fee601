#include "faults/actuator_faults.h"

#include <algorithm>
#include <cmath>

#include "faults/fault_random.h"

namespace sbw::faults {

void ActuatorEffectiveness::affine(ActuatorTerms& t, double level, double) const {
  t.eta *= blend(1.0, p_.eta, level);
  t.u_k += level >= 1.0 ? p_.u_k : level * p_.u_k;
}

double ActuatorTotalLoss::after(double u, double level, double) const { return blend(u, 0.0, level); }

double ActuatorStuck::after(double u, double level, double stuck_value) const { return blend(u, stuck_value, level); }

double ActuatorSaturation::after(double u, double level, double) const {
  // Along a ramp the limit comes down from |u| to its value.
  const double limit = blend(std::fabs(u), p_.limit, level);
  return std::clamp(u, -limit, limit);
}

void ActuatorDrift::affine(ActuatorTerms& t, double level, double since_onset) const {
  t.u_k += level * p_.rate * since_onset;
}

void ActuatorOscillatingBias::affine(ActuatorTerms& t, double level, double since_onset) const {
  t.u_k += level * p_.amplitude * std::sin(p_.frequency * since_onset);
}

}  // namespace sbw::faults
