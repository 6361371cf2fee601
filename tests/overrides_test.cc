// `--set dotted.path=value`: the one way to vary a run. Overrides are applied
// to the YAML tree before parsing, so a bad override gets the checks and the
// located errors of a bad file, naming `--set` and the key path.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "deployment/overrides.h"
#include "test_support/deployments.h"

namespace sbw {
namespace {

std::string error_of(const Overrides& overrides) {
  try {
    testing::load_repo_deployment("paper.yaml", overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string parse_error_of(const std::string& assignment) {
  try {
    Override::parse(assignment);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Overrides, UnknownPathIsAnUnknownKeyAtTheOverride) {
  const std::string e = error_of({{"components.plant.params.sbustep", "3"}});
  EXPECT_EQ(e.rfind("--set components.plant.params.sbustep=3: components.plant.params.sbustep: unknown key (known "
                    "keys here: ",
                    0),
            0u)
      << e;
  EXPECT_EQ(error_of({{"sed", "3"}}).rfind("--set sed=3: sed: unknown key", 0), 0u);
  // A key below a component that takes no such section.
  EXPECT_EQ(
      error_of({{"components.sensor.params.nosie_std", "0.1"}})
          .rfind("--set components.sensor.params.nosie_std=0.1: components.sensor.params.nosie_std: unknown key", 0),
      0u);
}

TEST(Overrides, WrongTypeNamesTheOverrideAndThePath) {
  EXPECT_EQ(
      error_of({{"components.plant.params.substeps", "ten"}}),
      "--set components.plant.params.substeps=ten: components.plant.params.substeps: must be an integer, got 'ten'");
  EXPECT_EQ(error_of({{"components.plant.params.initial_state", "0.1"}}),
            "--set components.plant.params.initial_state=0.1: components.plant.params.initial_state: must be a list of "
            "numbers");
}

TEST(Overrides, OutOfRangeNamesTheOverrideThePathAndTheRule) {
  EXPECT_EQ(
      error_of({{"components.plant.params.substeps", "-2"}}),
      "--set components.plant.params.substeps=-2: components.plant.params.substeps: must be in [1, 10000], got -2");
  EXPECT_EQ(error_of({{"components.plant.params.initial_state[0]", "nan"}}),
            "--set components.plant.params.initial_state[0]=nan: components.plant.params.initial_state[0]: must be a "
            "finite number, got 'nan'");
  // A cross-field check of the section the override changed.
  const std::string e = error_of({{"components.observer.params.gains", "[1, 2, 3]"}});
  EXPECT_NE(e.find("components.observer.params: gains must have 2 entries"), std::string::npos) << e;
}

TEST(Overrides, MalformedAssignmentsAreRejectedBeforeAnythingIsRead) {
  EXPECT_EQ(parse_error_of("substeps"),
            "--set substeps: must be PATH=VALUE (for example components.plant.params.substeps=20)");
  EXPECT_EQ(parse_error_of("=3"), "--set =3: must be PATH=VALUE (for example components.plant.params.substeps=20)");
  EXPECT_EQ(parse_error_of("a..b=1"), "--set a..b=1: empty key in path 'a..b'");
  EXPECT_EQ(parse_error_of("a.=1"), "--set a.=1: empty key in path 'a.'");
  EXPECT_EQ(parse_error_of("a[x]=1"), "--set a[x]=1: bad list index in path 'a[x]' (write name[0])");
  EXPECT_EQ(error_of({{"components.plant.params.substeps", "[1,"}})
                .rfind("--set components.plant.params.substeps=[1,: the value is not valid YAML", 0),
            0u);
  EXPECT_EQ(error_of({{"seed.x", "1"}}), "--set seed.x=1: seed: is a value, it has no key 'x'");
  EXPECT_EQ(error_of({{"components.plant.params.initial_state[7]", "1"}}),
            "--set components.plant.params.initial_state[7]=1: components.plant.params.initial_state: has 4 entries, "
            "index 7 is out of range");
  EXPECT_EQ(error_of({{"name[0]", "1"}}), "--set name[0]=1: name: is not a list, cannot index it with [0]");
}

TEST(Overrides, ALaterOverrideWinsAndTheResolvedDeploymentHoldsIt) {
  const Deployment d = testing::load_repo_deployment(
      "paper.yaml", {{"components.plant.params.substeps", "20"}, {"components.plant.params.substeps", "30"}});
  EXPECT_NE(d.resolved_yaml.find("substeps: 30"), std::string::npos);
  // A parameter the file leaves at its default, in a section the file does not have.
  const Deployment noisy =
      testing::load_repo_deployment("paper.yaml", {{"components.sensor.params.noise_std", "0.002"}});
  EXPECT_NE(noisy.resolved_yaml.find("noise_std: 0.002"), std::string::npos);
  // A whole mapping as the value.
  const Deployment q =
      testing::load_repo_deployment("paper.yaml", {{"components.sensor.params", "{quantization: 0.001}"}});
  EXPECT_NE(q.resolved_yaml.find("quantization: 0.001"), std::string::npos);
}

// The same run by --set and by the equivalent edited file: the same bits.
TEST(Overrides, SetGivesTheSameBitsAsTheEquivalentEditedFile) {
  const std::string dir = testing::make_temp_dir("set_vs_file");
  std::string text = testing::read_file(testing::repo_deployment_path("paper.yaml"));
  const std::string from = "      k_psi: 0.05\n";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "      k_psi: 0.04\n");
  const std::string edited = dir + "/edited.yaml";
  std::ofstream(edited) << text;

  const std::string sbw = SBW_BINARY;
  const std::string by_file = sbw + " run " + edited + " --duration 3 --quiet --out " + dir + "/file > /dev/null";
  const std::string by_set = sbw + " run " + testing::repo_deployment_path("paper.yaml") +
                             " --duration 3 --quiet --set components.controller.params.k_psi=0.04 --out " + dir +
                             "/set > /dev/null";
  ASSERT_EQ(std::system(by_file.c_str()), 0);
  ASSERT_EQ(std::system(by_set.c_str()), 0);
  const std::string a = testing::read_file(dir + "/file/recording.csv");
  const std::string b = testing::read_file(dir + "/set/recording.csv");
  EXPECT_EQ(a.size(), b.size());
  EXPECT_TRUE(a == b) << "recordings differ";
  EXPECT_EQ(testing::read_file(dir + "/file/deployment.resolved.yaml"),
            testing::read_file(dir + "/set/deployment.resolved.yaml"));
  // And the unedited run differs: the override did something.
  const std::string plain = sbw + " run " + testing::repo_deployment_path("paper.yaml") +
                            " --duration 3 --quiet --out " + dir + "/plain > /dev/null";
  ASSERT_EQ(std::system(plain.c_str()), 0);
  EXPECT_FALSE(testing::read_file(dir + "/plain/recording.csv") == a);
  std::filesystem::remove_all(dir);
}

TEST(Overrides, CommandLineReportsABadOverrideWithExitCodeTwo) {
  const std::string dir = testing::make_temp_dir("set_cli");
  for (const char* command : {"validate", "run"}) {
    std::string cmd = std::string(SBW_BINARY) + " " + command + " " + testing::repo_deployment_path("paper.yaml") +
                      " --set components.plant.params.substeps=-2";
    if (std::string(command) == "run") cmd += " --out " + dir + "/out";
    cmd += " 2> " + dir + "/err.txt > /dev/null";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 2) << command;
    EXPECT_EQ(testing::read_file(dir + "/err.txt"),
              "error: --set components.plant.params.substeps=-2: components.plant.params.substeps: must be in [1, "
              "10000], got "
              "-2\n")
        << command;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/out")) << "nothing is written for a configuration error";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sbw
