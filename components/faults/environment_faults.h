#pragma once
// Environment faults: the plant's parameters change during the run (moved
// there by the schedule's level s; exactly the faulty value at s = 1).
//   cornering_stiffness  C_f, C_r times `factor` (a wet or icy road: factor < 1)
//   speed                v_x becomes `v_x_kmh`
//   friction             F_s (Coulomb friction of the rack) times `factor`

#include <vector>

#include "runtime/config.h"
#include "runtime/faults.h"

namespace sbw::faults {

class EnvironmentCorneringStiffness final : public EnvironmentEffect {
 public:
  struct Params {
    double factor = 0.5;
    template <class V>
    void visit(V& v) {
      v("factor", factor, positive());
    }
  };
  explicit EnvironmentCorneringStiffness(const Params& p) : p_(p) {}
  std::vector<ParamChange> changes() const override {
    return {{"c_f", ParamChange::Op::kScale, p_.factor}, {"c_r", ParamChange::Op::kScale, p_.factor}};
  }

 private:
  Params p_;
};

class EnvironmentSpeed final : public EnvironmentEffect {
 public:
  struct Params {
    double v_x_kmh = 60;
    template <class V>
    void visit(V& v) {
      v("v_x_kmh", v_x_kmh, positive());
    }
  };
  explicit EnvironmentSpeed(const Params& p) : p_(p) {}
  std::vector<ParamChange> changes() const override { return {{"v_x_kmh", ParamChange::Op::kSet, p_.v_x_kmh}}; }

 private:
  Params p_;
};

class EnvironmentFriction final : public EnvironmentEffect {
 public:
  struct Params {
    double factor = 2.0;
    template <class V>
    void visit(V& v) {
      v("factor", factor, non_negative());
    }
  };
  explicit EnvironmentFriction(const Params& p) : p_(p) {}
  std::vector<ParamChange> changes() const override { return {{"f_s", ParamChange::Op::kScale, p_.factor}}; }

 private:
  Params p_;
};

}  // namespace sbw::faults
