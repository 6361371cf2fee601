// Configuration errors: each names the file, the line and the key path, and
// the command line exits non-zero with that message.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "runtime/config.h"
#include "test_support/deployments.h"

namespace sbw {
namespace {

// A valid minimal deployment with one line replaceable.
std::string deployment_with(const std::string& extra_top, const std::string& plant_params) {
  return "name: t\n"           // line 1
         "period: 0.001\n"     // 2
         "duration: 0.01\n" +  // 3
         extra_top +           //
         "components:\n"       // 4 (+ lines of extra_top)
         "  plant:\n"
         "    type: plant\n"
         "    params:\n" +
         plant_params;
}

std::string error_of(const std::string& yaml) {
  try {
    testing::parse_text(yaml, "deployment/t.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ConfigErrors, UnknownTopLevelKey) {
  EXPECT_EQ(
      error_of(deployment_with("sed: 3\n", "      substeps: 4\n")),
      "deployment/t.yaml:4: sed: unknown key (known keys here: components, dds, description, duration, faults, hosts, "
      "mode, name, period, seed, transport)");
}

TEST(ConfigErrors, UnknownParameterKeyNamesTheWholePath) {
  const std::string e = error_of(deployment_with("", "      vehicle:\n        mass: 2000\n"));
  EXPECT_EQ(e.rfind("deployment/t.yaml:9: components.plant.params.vehicle.mass: unknown key", 0), 0u) << e;
}

TEST(ConfigErrors, WrongType) {
  EXPECT_EQ(error_of(deployment_with("", "      substeps: ten\n")),
            "deployment/t.yaml:8: components.plant.params.substeps: must be an integer, got 'ten'");
  EXPECT_EQ(error_of(deployment_with("", "      initial_state: 0.1\n")),
            "deployment/t.yaml:8: components.plant.params.initial_state: must be a list of numbers");
}

TEST(ConfigErrors, OutOfRange) {
  EXPECT_EQ(error_of(deployment_with("", "      substeps: 0\n")),
            "deployment/t.yaml:8: components.plant.params.substeps: must be in [1, 10000], got 0");
  EXPECT_EQ(error_of(deployment_with("", "      vehicle:\n        m: -3\n")),
            "deployment/t.yaml:9: components.plant.params.vehicle.m: must be > 0, got -3");
  const std::string bad_period = "name: t\nperiod: -0.001\nduration: 1\ncomponents: {}\n";
  EXPECT_EQ(error_of(bad_period), "deployment/t.yaml:2: period: must be > 0, got -0.001");
}

TEST(ConfigErrors, DurationMustBeWholePeriods) {
  const std::string e = error_of("period: 0.001\nduration: 0.0105\ncomponents: {}\n");
  EXPECT_EQ(e, "deployment/t.yaml:2: duration: must be a whole number of periods (0.001 s), got 0.0105 s");
}

TEST(ConfigErrors, UnknownComponentType) {
  const std::string e = error_of("components:\n  c:\n    type: lqr_controller\n");
  EXPECT_EQ(e.rfind("deployment/t.yaml:3: components.c.type: unknown component type 'lqr_controller' (known types: "
                    "adrc_controller, fault_injector, fuzzy_observer, pid_controller, plant, ppc_controller, recorder, "
                    "reference, "
                    "relay, run_metrics, sensor)",
                    0),
            0u)
      << e;
}

TEST(ConfigErrors, CrossFieldCheckNamesTheSection) {
  const std::string e = error_of(
      "components:\n  observer:\n    type: fuzzy_observer\n    params:\n      states: 4\n      gains: [1, 2]\n");
  EXPECT_NE(e.find("deployment/t.yaml:5: components.observer.params: gains must have 4 entries"), std::string::npos)
      << e;
}

TEST(ConfigErrors, MissingFile) {
  try {
    load_deployment("/nonexistent/nowhere.yaml", builtin_components());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/nowhere.yaml: cannot open deployment file: No such file or directory");
  }
}

TEST(ConfigErrors, YamlSyntaxError) {
  const std::string e = error_of("name: t\ncomponents:\n  a: [1, 2\n");
  EXPECT_EQ(e.rfind("deployment/t.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

TEST(ConfigErrors, UnknownRemapPortIsReportedAtLoad) {
  const Deployment d = testing::parse_text("components:\n  sensor:\n    type: sensor\n    remap: {nope: x}\n");
  try {
    DeploymentGraph(d, builtin_components(), BuildOptions{"", {}, "", /*check_wiring=*/false});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("components.sensor.remap.nope: component type 'sensor' has no port 'nope'"),
              std::string::npos)
        << e.what();
  }
}

// A topic nobody publishes is named at the reader's declaration, and a
// run that stops on it leaves no output directory behind (no stale RUNNING).
TEST(ConfigErrors, AnInputNoComponentPublishesNamesTheReadersLineAndWritesNothing) {
  const std::string dir = testing::make_temp_dir("cli_wiring");
  const std::string file = dir + "/unwired.yaml";
  std::ofstream(file) << "name: t\nperiod: 0.001\nduration: 0.01\ncomponents:\n"
                         "  sensor:\n    type: sensor\n";  // line 5: reads plant_state, which nothing publishes
  const std::string cmd = std::string(SBW_BINARY) + " run " + file + " --out " + dir + "/out 2>" + dir + "/err.txt";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_EQ(testing::read_file(dir + "/err.txt"),
            "error: " + file +
                ":5: components.sensor: input 'plant_state' of component 'sensor' reads topic "
                "'plant_state', which no component publishes\n");
  EXPECT_FALSE(std::filesystem::exists(dir + "/out")) << "a configuration error writes no output directory";
  std::filesystem::remove_all(dir);
}

// The command line: exit code 2 and the message on stderr.
TEST(ConfigErrors, CommandLineExitsWithCodeTwo) {
  const std::string dir = testing::make_temp_dir("cli_config");
  const std::string file = dir + "/bad.yaml";
  std::ofstream(file) << deployment_with("", "      substeps: -2\n");
  const std::string cmd = std::string(SBW_BINARY) + " validate " + file + " 2>" + dir + "/err.txt";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_EQ(testing::read_file(dir + "/err.txt"),
            "error: " + file + ":8: components.plant.params.substeps: must be in [1, 10000], got -2\n");
  const std::string run_cmd = std::string(SBW_BINARY) + " run " + file + " --out " + dir + "/out 2>/dev/null";
  const int run_status = std::system(run_cmd.c_str());
  EXPECT_EQ(WEXITSTATUS(run_status), 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sbw

namespace sbw {
namespace {

TEST(ConfigErrors, ControllerAndObserverMustAgree) {
  const Deployment d =
      testing::load_repo_deployment("paper.yaml", {{"components.controller.params.observer_gains", "[100.0, 3600.0]"}});
  try {
    DeploymentGraph(d, builtin_components(), BuildOptions{"", {}, "", /*check_wiring=*/false});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("components.controller.params: observer_gains [100, 3600] must equal the "
                                         "gains [120, 3600] of observer 'observer'"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace sbw

namespace sbw {
namespace {

TEST(ConfigErrors, AProcessCannotSpanHosts) {
  const std::string e = [] {
    try {
      testing::parse_text(
          "hosts: {a: {address: 10.0.0.1}, b: {address: 10.0.0.2}}\ncomponents:\n"
          "  s1: {type: sensor, host: a, process: p}\n  s2: {type: sensor, host: b, process: p}\n",
          "deployment/t.yaml");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  }();
  EXPECT_EQ(e, "deployment/t.yaml:4: components.s2: process 'p' cannot span hosts: 's1' is on 'a', 's2' on 'b'");
}

}  // namespace
}  // namespace sbw

namespace sbw {
namespace {

// dds.cyclonedds_processes / fastdds_processes name processes of the
// deployment, each once; DDS Security needs Fast DDS in every process.
TEST(ConfigErrors, ProcessesGivenTheOtherDdsImplementationMustExistOnceAndSecurityNeedsFastDds) {
  const std::string components = "components:\n  s1: {type: sensor}\n  s2: {type: sensor}\n";
  EXPECT_EQ(error_of("transport: dds\ndds:\n  cyclonedds_processes: [s1, nope]\n" + components),
            "deployment/t.yaml:3: dds.cyclonedds_processes: no process 'nope' (processes: s1, s2)");
  EXPECT_EQ(error_of("transport: dds\ndds:\n  cyclonedds_processes: [s1]\n  fastdds_processes: [s1]\n" + components),
            "deployment/t.yaml:3: dds.cyclonedds_processes: process 's1' is named twice");
  EXPECT_EQ(error_of("transport: dds\ndds:\n  implementation: opendds\n" + components),
            "deployment/t.yaml:3: dds.implementation: must be one of [fastdds, cyclonedds], got 'opendds'");
  const std::string secured =
      error_of("transport: dds\ndds:\n  implementation: cyclonedds\n  security: {enabled: true}\n" + components);
  EXPECT_NE(secured.find("dds.security is available with Fast DDS only, and process 's1' uses Cyclone DDS"),
            std::string::npos)
      << secured;
  const Deployment mixed = testing::parse_text("transport: dds\ndds:\n  cyclonedds_processes: [s2]\n" + components);
  EXPECT_EQ(mixed.dds.implementation_of("s1"), "fastdds");
  EXPECT_EQ(mixed.dds.implementation_of("s2"), "cyclonedds");
}

}  // namespace
}  // namespace sbw

namespace sbw {
namespace {

TEST(ConfigErrors, AReleaseOffsetMustBeShorterThanThePeriod) {
  EXPECT_EQ(error_of("components:\n  s1: {type: sensor, realtime: {offset_us: 1000}}\n"),
            "deployment/t.yaml:2: components.s1: realtime.offset_us: must be less than the period (1000 us), got 1000");
  EXPECT_EQ(testing::parse_text("components:\n  s1: {type: sensor, realtime: {offset_us: 999}}\n")
                .find("s1")
                ->realtime.offset_us,
            999);
}

TEST(ConfigErrors, APauseLimitIsAtLeastTwoPeriodsAndNeedsEveryProcessOnOneHost) {
  EXPECT_EQ(error_of("components:\n  p: {type: plant, realtime: {pause_after_us: 1500}}\n"),
            "deployment/t.yaml:2: components.p: realtime.pause_after_us: must be 0 (never) or at least two periods "
            "(2000 us), got 1500");
  EXPECT_EQ(testing::parse_text("components:\n  p: {type: plant, realtime: {pause_after_us: 20000}}\n")
                .find("p")
                ->realtime.pause_after_us,
            20000);
  EXPECT_EQ(
      error_of("mode: realtime\nhosts: {a: {address: 10.0.0.1}, b: {address: 10.0.0.2}}\ncomponents:\n"
               "  s1: {type: sensor, host: a, realtime: {pause_after_us: 20000}}\n  s2: {type: sensor, host: b}\n"),
      "deployment/t.yaml:4: components.s1: realtime.pause_after_us: every process must be on one host (the "
      "pause is shared through the run's directory), but 's1' is on 'a' and 's2' on 'b'; set it to 0 to run "
      "across hosts");
  // In lockstep nothing pauses: the same placement loads.
  EXPECT_EQ(testing::parse_text("hosts: {a: {address: 10.0.0.1}, b: {address: 10.0.0.2}}\ncomponents:\n"
                                "  s1: {type: sensor, host: a, realtime: {pause_after_us: 20000}}\n"
                                "  s2: {type: sensor, host: b}\n")
                .components.size(),
            2u);
}

TEST(ConfigErrors, AWaitForALateDelayedInputMustBeShorterThanThePeriod) {
  EXPECT_EQ(error_of("components:\n  p: {type: plant, realtime: {delayed_wait_us: 1000}}\n"),
            "deployment/t.yaml:2: components.p: realtime.delayed_wait_us: must be less than the period (1000 us), got "
            "1000");
  EXPECT_EQ(testing::parse_text("components:\n  p: {type: plant, realtime: {delayed_wait_us: 300}}\n")
                .find("p")
                ->realtime.delayed_wait_us,
            300);
}

}  // namespace
}  // namespace sbw
