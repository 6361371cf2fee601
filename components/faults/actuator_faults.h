#pragma once
// Actuator faults (category actuator), applied by the fault injector that
// publishes the target topic. With eta, u_k from the affine kinds (eq. 6):
//   u = eta u_m + u_k
// then the others, in declaration order. `s` is the schedule's level (1, or
// rising along a ramp), tau the time since the window began.
//   effectiveness     eta *= 1 - s (1 - eta_f),  u_k += s u_k_f      (the paper's fault, eq. 6-7)
//   total_loss        u = (1 - s) u                                 (no torque at all)
//   stuck             u = u_s + (1 - s)(u - u_s), u_s = u of the step before the window
//   saturation        u = clamp(u, -L, L), L = limit (along a ramp L comes down from |u| to limit)
//   drift             u_k += s r tau                                 (bias growing in time)
//   oscillating_bias  u_k += s A sin(w tau)

#include "runtime/config.h"
#include "runtime/faults.h"

namespace sbw::faults {

class ActuatorEffectiveness final : public ActuatorEffect {
 public:
  struct Params {
    double eta = 1.0;  // effectiveness in (0, 1]
    double u_k = 0.0;  // bias torque [N m]
    template <class V>
    void visit(V& v) {
      v("eta", eta, above_up_to(0.0, 1.0));
      v("u_k", u_k);
    }
  };
  explicit ActuatorEffectiveness(const Params& p) : p_(p) {}
  void affine(ActuatorTerms& t, double level, double) const override;

 private:
  Params p_;
};

class ActuatorTotalLoss final : public ActuatorEffect {
 public:
  struct Params {
    template <class V>
    void visit(V&) {}
  };
  explicit ActuatorTotalLoss(const Params&) {}
  double after(double u, double level, double) const override;
};

class ActuatorStuck final : public ActuatorEffect {
 public:
  struct Params {
    template <class V>
    void visit(V&) {}
  };
  explicit ActuatorStuck(const Params&) {}
  double after(double u, double level, double stuck_value) const override;
};

class ActuatorSaturation final : public ActuatorEffect {
 public:
  struct Params {
    double limit = 0;  // [N m]
    template <class V>
    void visit(V& v) {
      v("limit", limit, non_negative());
    }
  };
  explicit ActuatorSaturation(const Params& p) : p_(p) {}
  double after(double u, double level, double) const override;

 private:
  Params p_;
};

class ActuatorDrift final : public ActuatorEffect {
 public:
  struct Params {
    double rate = 0;  // [N m / s]
    template <class V>
    void visit(V& v) {
      v("rate", rate);
    }
  };
  explicit ActuatorDrift(const Params& p) : p_(p) {}
  void affine(ActuatorTerms& t, double level, double since_onset) const override;

 private:
  Params p_;
};

class ActuatorOscillatingBias final : public ActuatorEffect {
 public:
  struct Params {
    double amplitude = 0;  // [N m]
    double frequency = 1;  // [rad/s]
    template <class V>
    void visit(V& v) {
      v("amplitude", amplitude);
      v("frequency", frequency, non_negative());
    }
  };
  explicit ActuatorOscillatingBias(const Params& p) : p_(p) {}
  void affine(ActuatorTerms& t, double level, double since_onset) const override;

 private:
  Params p_;
};

}  // namespace sbw::faults
