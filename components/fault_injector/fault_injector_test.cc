// Fault windows (eq. 6-7) exactly as specified, to the step.
#include "fault_injector/fault_injector.h"

#include <gtest/gtest.h>

#include "test_support/component_harness.h"
#include "test_support/deployments.h"

namespace sbw {
namespace {

TEST(FaultSchedule, PaperPatternIsOddMultiplesOfTStar) {
  fault::Intermittent paper{5.0, 0.8, 5.0};
  const fault::Schedule s({}, paper);
  const int64_t ms = 1'000'000;
  // [5,10), [15,20), [25,30) faulty; [0,5), [10,15), [20,25) healthy.
  for (int64_t k = 0; k < 35000; ++k) {
    const bool expect = (k >= 5000 && k < 10000) || (k >= 15000 && k < 20000) || (k >= 25000 && k < 30000);
    const fault::ActiveFault f = s.at(k * ms);
    ASSERT_EQ(f.active, expect) << "step " << k;
    ASSERT_EQ(f.eta, expect ? 0.8 : 1.0);
    ASSERT_EQ(f.u_k, expect ? 5.0 : 0.0);
  }
}

TEST(FaultSchedule, ExplicitWindowsAreHalfOpen) {
  const fault::Schedule s({{1.5, 2.0, 0.5, -3.0}}, {});
  EXPECT_FALSE(s.at(1'499'999'999).active);
  EXPECT_TRUE(s.at(1'500'000'000).active);
  EXPECT_TRUE(s.at(1'999'999'999).active);
  EXPECT_FALSE(s.at(2'000'000'000).active);
  EXPECT_EQ(s.at(1'700'000'000).eta, 0.5);
  EXPECT_EQ(s.at(1'700'000'000).u_k, -3.0);
}

TEST(FaultInjector, AppliesEtaTimesCommandPlusBias) {
  FaultInjectorComponent::Params p;
  p.windows = {{0.002, 0.004, 0.8, 5.0}};
  testing::ComponentHarness h(std::make_unique<FaultInjectorComponent>("fi", p, BuildContext{0, 1'000'000, 1, 10, ""}));
  for (int64_t k = 0; k < 6; ++k) {
    msg::ActuatorCommand c;
    c.u_m(10.0);
    h.feed("command", k, c);
    ASSERT_TRUE(h.step(k).is_ok());
    const auto& a = h.output<msg::Actuation>("actuation");
    const bool faulty = k == 2 || k == 3;
    EXPECT_EQ(a.u(), faulty ? 0.8 * 10.0 + 5.0 : 10.0) << k;
    EXPECT_EQ(a.eta(), faulty ? 0.8 : 1.0);
  }
}

TEST(FaultInjector, OverlappingWindowsAreRejected) {
  const std::string yaml = R"(
components:
  fi:
    type: fault_injector
    params:
      windows:
        - {start: 1.0, end: 3.0, eta: 0.9, u_k: 0}
        - {start: 2.0, end: 4.0, eta: 0.9, u_k: 0}
)";
  try {
    testing::parse_text(yaml, "overlap.yaml");
    FAIL() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("windows[1] overlaps windows[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("overlap.yaml:6: components.fi.params"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sbw
