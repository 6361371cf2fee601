// Plant: the vehicle model (eq. 2-4) against the linear single-track model,
// torque signs, and the RK4 integrator's order of convergence.
#include "plant/plant.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "plant/cosine_near.h"
#include "plant/vehicle_model.h"
#include "test_support/component_harness.h"

namespace sbw {
namespace {

using plant::Coefficients;
using plant::State;
using plant::VehicleParams;

TEST(VehicleModel, LateralDynamicsConvergeToBicycleSteadyState) {
  const VehicleParams p;
  const Coefficients k(p);
  for (double delta : {0.02, 0.1, -0.3}) {
    // Hold the steering angle: integrate only beta and yaw rate.
    State x{delta, 0.0, 0.0, 0.0};
    const double h = 1e-3;
    for (int i = 0; i < 20000; ++i) {
      auto f = [&](const State& s) {
        State d = plant::derivative(k, s, 0.0, 0.0);
        return std::array<double, 2>{d[1], d[2]};
      };
      auto stage = [&](double a, const std::array<double, 2>& kk) {
        return State{delta, x[1] + a * kk[0], x[2] + a * kk[1], 0.0};
      };
      auto k1 = f(x), k2 = f(stage(h / 2, k1)), k3 = f(stage(h / 2, k2)), k4 = f(stage(h, k3));
      x[1] += h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]);
      x[2] += h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]);
    }
    const auto ss = plant::lateral_steady_state(p, delta);
    EXPECT_NEAR(x[1], ss[0], 1e-9 * std::fabs(ss[0]) + 1e-12) << "beta, delta = " << delta;
    EXPECT_NEAR(x[2], ss[1], 1e-9 * std::fabs(ss[1]) + 1e-12) << "yaw rate, delta = " << delta;
    // Physical sense: positive steering gives positive yaw rate.
    EXPECT_GT(x[2] * delta, 0.0);
  }
}

TEST(VehicleModel, SelfAligningTorqueOpposesSteeringAngle) {
  const VehicleParams p;
  const Coefficients k(p);
  const State x{0.1, 0.0, 0.0, 0.0};
  EXPECT_NEAR(plant::self_aligning_torque(p, x), 30000 * 0.044 * 0.1, 1e-9);
  EXPECT_LT(plant::derivative(k, x, 0.0, 0.0)[3], 0.0) << "a positive angle must be pulled back";
  EXPECT_GT(plant::derivative(k, State{-0.1, 0.0, 0.0, 0.0}, 0.0, 0.0)[3], 0.0);
  // Sideslip reduces the slip angle of the front tyre, hence the torque.
  EXPECT_LT(plant::self_aligning_torque(p, State{0.1, 0.05, 0.0, 0.0}), plant::self_aligning_torque(p, x));
}

TEST(VehicleModel, CoulombFrictionOpposesSteeringRate) {
  VehicleParams p;
  VehicleParams frictionless = p;
  frictionless.f_s = 0;
  const Coefficients k(p), k0(frictionless);
  for (double rate : {0.5, -0.5}) {
    const State x{0.0, 0.0, 0.0, rate};
    const double with = plant::derivative(k, x, 0.0, 0.0)[3];
    const double without = plant::derivative(k0, x, 0.0, 0.0)[3];
    EXPECT_NEAR(with - without, -std::copysign(p.f_s / p.j_eq(), rate), 1e-12);
  }
  EXPECT_EQ(plant::friction_torque(p, 0.0), 0.0);
  EXPECT_EQ(plant::friction_torque(p, 1e-9), p.f_s);
}

// The stage cosines of the plant's RK4 (cosine_near.h) against std::cos: within
// 2 ulp of 1 wherever the Taylor form is used (|e| <= 1/64), exactly std::cos
// beyond it, and across the sign changes of delta_f and of cos itself.
TEST(CosineNear, StaysWithinTwoUlpOfStdCosNearTheReferenceAngle) {
  const double ulp = std::ldexp(1.0, -52);
  double worst = 0;
  for (double d0 : {0.0, 1e-7, -0.03, 0.1, -0.5, 1.0, 1.5707963267948966, 3.0, -20.0}) {
    const plant::CosineNear c(d0);
    for (int i = -1000; i <= 1000; ++i) {
      const double d = d0 + plant::CosineNear::kMaxOffset * i / 1000.0;
      worst = std::max(worst, std::fabs(c(d) - std::cos(d)));
    }
    for (double far : {0.02, -0.5, 7.0}) EXPECT_EQ(c(d0 + far), std::cos(d0 + far)) << "beyond the Taylor range";
    EXPECT_TRUE(std::isnan(c(std::nan("")))) << "NaN stays NaN";
  }
  EXPECT_LE(worst, 2 * ulp);
  EXPECT_GT(worst, 0.0) << "the Taylor form is in use (else this test checks nothing)";
}

TEST(VehicleModel, MotorTorqueAndDisturbanceEnterWithKnownGain) {
  const VehicleParams p;
  const Coefficients k(p);
  const State x{0.0, 0.0, 0.0, 0.0};
  EXPECT_NEAR(plant::derivative(k, x, 1.0, 0.0)[3], p.h_bar(), 1e-12);
  EXPECT_NEAR(plant::derivative(k, x, 0.0, 2.0)[3], 2.0, 1e-12);
  EXPECT_NEAR(p.j_eq(), 5.6, 1e-12);
}

// delta_f(1 s) of the plant component under a smooth torque, for a substep count.
double final_angle(int64_t substeps) {
  PlantComponent::Params params;
  params.vehicle.f_s = 0;  // Coulomb friction is discontinuous: it would cap the order
  params.substeps = substeps;
  params.initial_state = {0.1, 0.0, 0.0, 0.0};
  BuildContext ctx{0, 10'000'000, 1, 100, ""};
  testing::ComponentHarness h(std::make_unique<PlantComponent>("plant", params, ctx), 10'000'000);
  for (int64_t k = 0; k <= 100; ++k) {
    msg::Actuation a;
    a.u(20.0 * std::sin(0.07 * static_cast<double>(k)));
    h.feed("actuation", k - 1, a);
    EXPECT_TRUE(h.step(k).is_ok());
  }
  return h.output<msg::PlantState>("plant_state").delta_f();
}

TEST(Plant, Rk4SubstepsConvergeAtFourthOrder) {
  const double reference = final_angle(1280);
  const double e1 = std::fabs(final_angle(10) - reference);
  const double e2 = std::fabs(final_angle(20) - reference);
  const double e3 = std::fabs(final_angle(40) - reference);
  ASSERT_GT(e2, 0.0);
  // Halving the substep divides the error by 2^4 = 16 for a 4th-order method.
  EXPECT_NEAR(e1 / e2, 16.0, 3.0) << e1 << " " << e2;
  EXPECT_NEAR(e2 / e3, 16.0, 3.0) << e2 << " " << e3;
}

TEST(Plant, InitialStateIsPublishedAtStepZeroAndTorqueIsHeld) {
  PlantComponent::Params params;
  BuildContext ctx{0, 1'000'000, 1, 10, ""};
  testing::ComponentHarness h(std::make_unique<PlantComponent>("plant", params, ctx));
  h.feed("actuation", -1, msg::Actuation{});
  ASSERT_TRUE(h.step(0).is_ok());
  EXPECT_EQ(h.output<msg::PlantState>("plant_state").delta_f(), 0.1);
  msg::Actuation a;
  a.u(30.0);
  h.feed("actuation", 0, a);
  ASSERT_TRUE(h.step(1).is_ok());
  // 30 N m against 132 N m of aligning torque: still pulled back, but less than with u = 0.
  const double with_torque = h.output<msg::PlantState>("plant_state").delta_f_dot();
  testing::ComponentHarness h0(std::make_unique<PlantComponent>("plant", params, ctx));
  h0.feed("actuation", -1, msg::Actuation{});
  h0.step(0);
  h0.feed("actuation", 0, msg::Actuation{});
  h0.step(1);
  EXPECT_GT(with_torque, h0.output<msg::PlantState>("plant_state").delta_f_dot());
}

TEST(Plant, ReportsDivergenceInsteadOfPublishingGarbage) {
  PlantComponent::Params params;
  params.divergence_limit = 10.0;
  BuildContext ctx{0, 1'000'000, 1, 10, ""};
  testing::ComponentHarness h(std::make_unique<PlantComponent>("plant", params, ctx));
  h.feed("actuation", -1, msg::Actuation{});
  ASSERT_TRUE(h.step(0).is_ok());
  msg::Actuation a;
  a.u(-5.4e5);
  h.feed("actuation", 0, a);
  StepStatus s = h.step(1);
  EXPECT_EQ(s.code, StepStatus::Code::kDiverged);
  EXPECT_NE(s.message.find("divergence limit"), std::string::npos) << s.message;
}

TEST(Plant, TorqueSaturationLimitsAppliedTorque) {
  PlantComponent::Params limited;
  limited.torque_limit = 10.0;
  PlantComponent::Params ten = limited;
  ten.torque_limit = 0;
  BuildContext ctx{0, 1'000'000, 1, 10, ""};
  auto run = [&](const PlantComponent::Params& p, double u) {
    testing::ComponentHarness h(std::make_unique<PlantComponent>("plant", p, ctx));
    h.feed("actuation", -1, msg::Actuation{});
    h.step(0);
    msg::Actuation a;
    a.u(u);
    h.feed("actuation", 0, a);
    h.step(1);
    return h.output<msg::PlantState>("plant_state").delta_f_dot();
  };
  EXPECT_EQ(run(limited, 500.0), run(ten, 10.0));
}

}  // namespace
}  // namespace sbw
