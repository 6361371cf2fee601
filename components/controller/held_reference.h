#pragma once
// A reference sample that arrived `age` seconds ago, carried forward along
// its own derivatives (second order; y_d'' and mu'' held): what a controller
// with `held_inputs: predict` uses at a step that brought no new reference
// (docs/faults.md, "Held samples"). The reference is smooth and carries its
// exact derivatives, so over a few periods this is accurate to O(age^3).

#include "sbw/msg/sbw_topics.h"

namespace sbw {

inline msg::Reference extrapolated_reference(const msg::Reference& r, double age) {
  msg::Reference out = r;
  const double half_age2 = 0.5 * age * age;
  out.y_d(r.y_d() + r.y_d_dot() * age + r.y_d_ddot() * half_age2);
  out.y_d_dot(r.y_d_dot() + r.y_d_ddot() * age);
  out.mu(r.mu() + r.mu_dot() * age + r.mu_ddot() * half_age2);
  out.mu_dot(r.mu_dot() + r.mu_ddot() * age);
  return out;
}

}  // namespace sbw
