// The sensor alone: exact pass-through, quantization, seeded noise.
#include "sensor/sensor.h"

#include <gtest/gtest.h>

#include <cmath>

#include "test_support/component_harness.h"

namespace sbw {
namespace {

double measure(const SensorComponent::Params& p, uint64_t seed, double angle, int64_t k = 0) {
  testing::ComponentHarness h(std::make_unique<SensorComponent>("sensor", p, BuildContext{seed, 1'000'000, 1, 10, ""}));
  double y = 0;
  for (int64_t i = 0; i <= k; ++i) {
    msg::PlantState x;
    x.delta_f(angle);
    h.feed("plant_state", i, x);
    EXPECT_TRUE(h.step(i).is_ok());
    y = h.output<msg::Measurement>("measurement").y();
  }
  return y;
}

TEST(Sensor, PassesTheAngleThroughExactlyByDefault) { EXPECT_EQ(measure({}, 1, 0.123456789), 0.123456789); }

TEST(Sensor, QuantizesToTheResolution) {
  SensorComponent::Params p;
  p.quantization = 0.001;
  EXPECT_DOUBLE_EQ(measure(p, 1, 0.12345), 0.123);
  EXPECT_DOUBLE_EQ(measure(p, 1, -0.12351), -0.124);
}

TEST(Sensor, NoiseIsSeededAndHasTheConfiguredSpread) {
  SensorComponent::Params p;
  p.noise_std = 0.01;
  EXPECT_EQ(measure(p, 42, 0.1, 5), measure(p, 42, 0.1, 5)) << "same seed, same noise";
  EXPECT_NE(measure(p, 42, 0.1, 5), measure(p, 43, 0.1, 5));
  // Sample standard deviation over 2000 steps within 10 % of 0.01.
  testing::ComponentHarness h(std::make_unique<SensorComponent>("sensor", p, BuildContext{7, 1'000'000, 1, 2000, ""}));
  double sum = 0, sum_sq = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    h.feed("plant_state", k, msg::PlantState{});
    h.step(k);
    const double y = h.output<msg::Measurement>("measurement").y();
    sum += y;
    sum_sq += y * y;
  }
  const double mean = sum / n, sd = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.001);
  EXPECT_NEAR(sd, 0.01, 0.001);
}

}  // namespace
}  // namespace sbw
