// The runtime's contract with components and with campaigns: reset() gives
// back a fresh graph, the scenario hash names what is simulated (not how or
// where), the verdict and the exit code say whether the funnel held, and a
// port cannot exist undeclared or be declared after wiring.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <type_traits>

#include "run/exit_codes.h"
#include "runtime/local_transport.h"
#include "test_support/component_harness.h"
#include "test_support/deployments.h"

namespace sbw {
namespace {

// --- reset() -----------------------------------------------------------------

struct ResetCase {
  std::string deployment;
  Overrides overrides;
};

// Between them these cover every built-in component type (checked below).
std::vector<ResetCase> reset_cases() {
  return {{"paper.yaml", {{"components.sensor.params.noise_std", "0.0005"}, set_duration(2.0)}},
          {"paper-no-dsc.yaml", {set_duration(2.0)}},
          {"paper-as-published.yaml", {}},  // diverges at step 1: reset after a failed run
          {"baseline-pid.yaml", {set_duration(2.0)}},
          {"baseline-adrc.yaml", {set_duration(2.0)}},
          {"pingpong-dds.yaml", {{"transport", "local"}, set_duration(0.5), {"components.recorder.type", "recorder"}}}};
}

TEST(Reset, EveryBuiltInComponentTypeIsCovered) {
  std::set<std::string> covered;
  for (const ResetCase& c : reset_cases())
    for (const ComponentSpec& s : testing::load_repo_deployment(c.deployment, c.overrides).components)
      covered.insert(s.type);
  const std::vector<std::string> all = builtin_components().names();
  EXPECT_EQ(covered, std::set<std::string>(all.begin(), all.end()));
}

TEST(Reset, ARunAfterResetGivesTheBitsOfAFreshProcess) {
  for (const ResetCase& c : reset_cases()) {
    SCOPED_TRACE(c.deployment);
    const std::string dir = testing::make_temp_dir("reset");
    // A fresh process: the sbw command.
    std::string cmd = std::string(SBW_BINARY) + " run " + testing::repo_deployment_path(c.deployment) +
                      " --quiet --out " + dir + "/fresh";
    for (const std::string& a : testing::set_arguments(c.overrides)) cmd += " '" + a + "'";
    cmd += " > /dev/null";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    // One graph, run, reset, run again.
    const Deployment d = testing::load_repo_deployment(c.deployment, c.overrides);
    std::filesystem::create_directories(dir + "/again");
    LocalTransport transport;
    DeploymentGraph built(d, builtin_components(), BuildOptions{dir + "/again", {}, ""});
    RunGraph graph(built, transport);
    Executor& executor = graph.executor();
    const RunOutcome first = executor.run(d.steps);
    const std::string first_csv = testing::read_file(dir + "/again/recording.csv");
    executor.reset();
    const RunOutcome second = executor.run(d.steps);
    EXPECT_EQ(first.code, second.code);
    EXPECT_EQ(first.steps_completed, second.steps_completed);
    const std::string fresh = testing::read_file(dir + "/fresh/recording.csv");
    const std::string again = testing::read_file(dir + "/again/recording.csv");
    EXPECT_EQ(fresh.size(), again.size());
    EXPECT_TRUE(fresh == again) << "the run after reset() differs from a fresh process";
    EXPECT_TRUE(first_csv == again) << "the second run differs from the first";
    const RunResults results = executor.results();
    if (results.metrics) {
      const nlohmann::json summary = nlohmann::json::parse(testing::read_file(dir + "/fresh/summary.json"));
      EXPECT_EQ(results.metrics->max_funnel_ratio, summary["max_funnel_ratio"].get<double>());
      EXPECT_EQ(results.metrics->chattering, summary["chattering_total_variation_u_m"].get<double>());
    }
    std::filesystem::remove_all(dir);
  }
}

// --- identity ------------------------------------------------------------------

TEST(ScenarioHash, IsTheSameInOneProcessAndOverDds) {
  const Deployment one = testing::load_repo_deployment("paper-distributed.yaml", {{"transport", "local"}});
  const Deployment seven = testing::load_repo_deployment("paper-distributed.yaml");
  const Deployment three = testing::load_repo_deployment("paper-hil.yaml");
  EXPECT_EQ(one.scenario_hash, seven.scenario_hash);
  EXPECT_EQ(one.scenario_hash, three.scenario_hash);
  // paper.yaml's DSC filter is faster (kappa 0.02 against 0.1): another scenario.
  EXPECT_NE(testing::load_repo_deployment("paper.yaml").scenario_hash, seven.scenario_hash);
  EXPECT_NE(one.hash, seven.hash) << "the deployment hash still covers transport and placement";
  // Another domain or placement: the same scenario - the placement of the
  // threads too (real-time scheduling: which CPUs, which priority).
  EXPECT_EQ(seven.scenario_hash,
            testing::load_repo_deployment("paper-distributed.yaml", {set_domain_id(77), {"dds.lookahead", "4"}})
                .scenario_hash);
  EXPECT_EQ(seven.scenario_hash,
            testing::load_repo_deployment(
                "paper-distributed.yaml",
                {{"components.plant.realtime", "{cpus: [0], priority: 50, lock_memory: true, cpu_dma_latency_us: 0}"}})
                .scenario_hash);
  // Pausing after a stall moves the run's clock, not what a step computes.
  EXPECT_EQ(seven.scenario_hash,
            testing::load_repo_deployment("paper-distributed.yaml", {{"components.plant.realtime.pause_after_us", "0"}})
                .scenario_hash);
  // What a real-time step does with late inputs is the scenario.
  EXPECT_NE(seven.scenario_hash,
            testing::load_repo_deployment("paper-distributed.yaml", {{"components.plant.realtime.stale_limit", "10"}})
                .scenario_hash);
  // Anything simulated: another scenario.
  EXPECT_NE(one.scenario_hash, testing::load_repo_deployment("paper.yaml", {set_seed(2)}).scenario_hash);
  EXPECT_NE(one.scenario_hash,
            testing::load_repo_deployment("paper.yaml", {{"faults.paper.params.u_k", "6"}}).scenario_hash);
  EXPECT_NE(one.scenario_hash, testing::load_repo_deployment("paper.yaml", {set_duration(10.0)}).scenario_hash);
}

TEST(ScenarioHash, IsWrittenToTheSummary) {
  testing::FinishedRun r = testing::run_to_files("paper.yaml", "scenario_hash", {set_duration(0.1)});
  const Deployment d = testing::load_repo_deployment("paper.yaml", {set_duration(0.1)});
  EXPECT_EQ(r.summary["scenario_hash"], fmt::format("{:016x}", d.scenario_hash));
  std::filesystem::remove_all(r.dir);
}

// --- verdict and exit codes --------------------------------------------------------

int sbw_run(const std::string& deployment, const std::vector<std::string>& args, const std::string& out) {
  std::string cmd =
      std::string(SBW_BINARY) + " run " + testing::repo_deployment_path(deployment) + " --quiet --out " + out;
  for (const std::string& a : args) cmd += " '" + a + "'";
  cmd += " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Verdict, SaysWhetherTheFunnelHeldAndTheExitCodeFollows) {
  const std::string dir = testing::make_temp_dir("verdict");
  auto verdict = [&](const std::string& run) {
    return nlohmann::json::parse(testing::read_file(dir + "/" + run + "/summary.json"))["verdict"].get<std::string>();
  };
  EXPECT_EQ(sbw_run("paper.yaml", {"--duration", "5"}, dir + "/held"), kExitHeld);
  EXPECT_EQ(verdict("held"), "held");
  // The same run judged against a funnel of 0.3 mu: it completes outside it.
  EXPECT_EQ(sbw_run("paper.yaml",
                    {"--duration", "5", "--set", "components.metrics.params.rho_min=0.3", "--set",
                     "components.metrics.params.rho_max=0.3"},
                    dir + "/violated"),
            kExitViolated);
  EXPECT_EQ(verdict("violated"), "violated");
  const auto violated = nlohmann::json::parse(testing::read_file(dir + "/violated/summary.json"));
  EXPECT_EQ(violated["outcome"], "completed");
  EXPECT_GT(violated["funnel_violations"]["count"].get<int64_t>(), 0);
  EXPECT_EQ(sbw_run("paper-as-published.yaml", {}, dir + "/diverged"), kExitDiverged);
  EXPECT_EQ(verdict("diverged"), "diverged");
  // Nothing to judge without a run_metrics component.
  EXPECT_EQ(sbw_run("pingpong-dds.yaml", {"--set", "transport=local", "--duration", "0.1"}, dir + "/unjudged"),
            kExitHeld);
  EXPECT_EQ(verdict("unjudged"), "completed");
  std::filesystem::remove_all(dir);
}

TEST(Verdict, FailedRunsAreFailed) {
  RunOutcome failed = RunOutcome::failure(FailureKind::kPeerLost, 12, "observer", "'controller' is gone", "controller");
  RunResults with_metrics;
  with_metrics.metrics = RunMetrics{};
  EXPECT_EQ(verdict_of(failed, with_metrics), Verdict::kFailed);
  EXPECT_EQ(exit_code_of(Verdict::kFailed), kExitFailed);
  EXPECT_TRUE(is_consequence(failed.kind));
  EXPECT_FALSE(is_consequence(FailureKind::kProcessDied));
  EXPECT_EQ(failure_kind_of(failure_kind_name(FailureKind::kInputTimeout)), FailureKind::kInputTimeout);
}

// --- ports -------------------------------------------------------------------------

// Ports exist only through declare_input / declare_output: no undeclared port.
static_assert(
    !std::is_constructible_v<InputPort<msg::Measurement>, std::string, Delay, msg::Measurement, WhenStale, Wiring>);
static_assert(!std::is_constructible_v<OutputPort<msg::Measurement>, std::string>);

class LateDeclarer final : public Component {
 public:
  LateDeclarer() : Component("late") {}
  StepStatus step(const StepContext&) override {
    declare_output<msg::Measurement>("too_late");
    return StepStatus::ok();
  }
  void reset() override {}
  OutputPort<msg::Measurement>& out_ = declare_output<msg::Measurement>("out");
};

TEST(Ports, DeclaringAPortAfterWiringStopsTheRunNamingIt) {
  std::vector<ScheduledComponent> cs;
  cs.push_back({std::make_unique<LateDeclarer>(), 1});
  LocalTransport t;
  Executor ex(std::move(cs), t, {});
  const RunOutcome o = ex.run(3);
  EXPECT_EQ(o.kind, FailureKind::kException);
  EXPECT_EQ(o.component, "late");
  EXPECT_NE(o.message.find("component 'late' declares port 'too_late' after it was wired"), std::string::npos)
      << o.message;
}

class Twice final : public Component {
 public:
  Twice() : Component("twice") { declare_output<msg::Measurement>("out"); }
  StepStatus step(const StepContext&) override { return StepStatus::ok(); }
  void reset() override {}
  OutputPort<msg::Measurement>& out_ = declare_output<msg::Measurement>("out");
};

TEST(Ports, APortNameIsDeclaredOnce) {
  try {
    Twice t;
    FAIL();
  } catch (const std::logic_error& e) {
    EXPECT_STREQ(e.what(), "component 'twice' declares port 'out' twice");
  }
}

// The test harness steps a component by the executor's rule: `every` and the finiteness check included.
class Counter final : public Component {
 public:
  explicit Counter(double value) : Component("counter"), value_(value) {}
  StepStatus step(const StepContext&) override {
    ++steps;
    out_.sample().y(value_);
    return StepStatus::ok();
  }
  void reset() override { steps = 0; }
  int steps = 0;

 private:
  double value_;
  OutputPort<msg::Measurement>& out_ = declare_output<msg::Measurement>("out");
};

TEST(Harness, FollowsTheExecutorsStepRule) {
  testing::ComponentHarness every_third(std::make_unique<Counter>(1.0), 1'000'000, 3);
  for (int64_t k = 0; k < 7; ++k) EXPECT_TRUE(every_third.step(k).is_ok());
  EXPECT_EQ(static_cast<Counter&>(every_third.component()).steps, 3) << "k = 0, 3, 6";
  testing::ComponentHarness nan(std::make_unique<Counter>(std::nan("")));
  try {
    nan.step(0);
    FAIL() << "a non-finite output must not pass";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("field 'y' is not finite"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sbw
