// DDS Security (docs/security.md): a secured run gives the bits of the
// one-process run; a participant without credentials on the run's domain
// neither reads a topic nor steers the wheels (the same participant does
// both against an unsecured run: the control that shows it is able to); a
// valid identity cannot publish what its permissions do not grant; missing
// or foreign credentials are named. Each test has its own DDS domain id.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "launch/security_init.h"
#include "test_support/deployments.h"
#include "test_support/processes.h"

namespace sbw {
namespace {

namespace fs = std::filesystem;

struct Exit {
  int code = -1;
  std::string log;
};

Exit run(const std::vector<std::string>& argv, const std::string& log, double timeout_s = 240) {
  Exit e;
  const int status = testing::wait_process(testing::start_process(argv, log), timeout_s);
  e.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  e.log = testing::read_file(log);
  return e;
}

// `sbw security init` of paper-secure.yaml into a fresh directory.
std::string init_into(const std::string& tag) {
  const std::string dir = testing::make_temp_dir(tag);
  const Exit e = run({SBW_BINARY, "security", "init", testing::repo_deployment_path("paper-secure.yaml"), "--set",
                      "dds.security.directory=" + dir + "/sec"},
                     dir + "/init.log", 60);
  EXPECT_EQ(e.code, 0) << e.log;
  return dir + "/sec";
}

std::vector<std::string> launch_argv(const std::string& deployment, const std::string& out, int domain,
                                     const std::string& security_dir, double duration) {
  std::vector<std::string> a = {SBW_BINARY,
                                "launch",
                                testing::repo_deployment_path(deployment),
                                "--out",
                                out,
                                "--domain-id",
                                std::to_string(domain),
                                "--duration",
                                std::to_string(duration),
                                "--quiet"};
  if (!security_dir.empty()) a.insert(a.end(), {"--set", "dds.security.directory=" + security_dir});
  return a;
}

// paper-distributed.yaml (paper-secure.yaml without security) in one process.
std::string one_process_recording(double duration) {
  const std::string dir = testing::make_temp_dir("secure_one_process");
  const Exit e = run({SBW_BINARY, "run", testing::repo_deployment_path("paper-distributed.yaml"), "--set",
                      "transport=local", "--out", dir, "--duration", std::to_string(duration), "--quiet"},
                     dir + "/run.log");
  EXPECT_EQ(e.code, 0) << e.log;
  return testing::read_file(dir + "/recording.csv");
}

// "received TOPIC N" and "injected N matched M" lines of the intruder.
std::map<std::string, long long> intruder_counts(const std::string& log) {
  std::map<std::string, long long> out;
  std::istringstream in(log);
  std::string word;
  while (in >> word) {
    if (word == "received") {
      std::string topic;
      long long n = 0;
      in >> topic >> n;
      out[topic] = n;
    } else if (word == "injected") {
      std::string m;
      in >> out["injected"] >> m >> out["matched"];
    }
  }
  return out;
}

struct AttackResult {
  Exit launch;
  Exit intruder;
  std::map<std::string, long long> counts;
  std::string recording;
};

AttackResult attack(const std::string& deployment, int domain, const std::string& security_dir, double duration,
                    double intruder_seconds) {
  AttackResult r;
  const std::string out = testing::make_temp_dir("attack_d" + std::to_string(domain));
  const pid_t intruder = testing::start_process(
      {SBW_INTRUDER_BINARY, testing::repo_deployment_path(deployment), "--domain", std::to_string(domain), "--seconds",
       std::to_string(intruder_seconds), "--publish-actuation", "300"},
      out + "/intruder.log");
  r.launch = run(launch_argv(deployment, out + "/run", domain, security_dir, duration), out + "/launch.log");
  const int status = testing::wait_process(intruder, intruder_seconds + 60);
  r.intruder.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.intruder.log = testing::read_file(out + "/intruder.log");
  r.counts = intruder_counts(r.intruder.log);
  if (fs::exists(out + "/run/recording.csv")) r.recording = testing::read_file(out + "/run/recording.csv");
  return r;
}

TEST(Security, SecuredRunIsByteIdenticalAndAnIntruderWithoutCredentialsNeitherReadsNorSteers) {
  const std::string sec = init_into("secure_run");
  const double duration = 3.0;
  AttackResult r = attack("paper-secure.yaml", 33, sec, duration, 25.0);
  ASSERT_EQ(r.launch.code, 0) << r.launch.log;
  ASSERT_EQ(r.intruder.code, 0) << r.intruder.log;
  ASSERT_TRUE(r.counts.count("actuation")) << r.intruder.log;
  for (const auto& [topic, n] : r.counts) {
    if (topic != "injected" && topic != "matched") {
      EXPECT_EQ(n, 0) << topic << " was read by the intruder\n" << r.intruder.log;
    }
  }
  EXPECT_GT(r.counts["injected"], 1000) << "the intruder kept publishing forged actuation samples";
  EXPECT_EQ(r.counts["matched"], 0) << "no reader of the run matched the intruder's writer";
  EXPECT_TRUE(r.recording == one_process_recording(duration)) << "the secured recording differs from one process";
}

// The control: the same intruder against the unsecured deployment reads the
// samples and its forged torque reaches the plant.
TEST(Security, TheSameIntruderReadsAndSteersAnUnsecuredRun) {
  const double duration = 3.0;
  AttackResult r = attack("paper-distributed.yaml", 34, "", duration, 10.0);
  ASSERT_EQ(r.intruder.code, 0) << r.intruder.log;
  // It reads the run's samples - of whichever topics exist before its forged
  // torques end the run: under load that can be before the first actuation
  // sample (seen in CI: 16 reference samples and a plant state, then the end).
  int64_t read = 0;
  for (const auto& [topic, n] : r.counts)
    if (topic != "injected" && topic != "matched") read += n;
  EXPECT_GT(read, 0) << r.intruder.log;
  EXPECT_GT(r.counts["matched"], 0) << r.intruder.log;
  EXPECT_FALSE(r.launch.code == 0 && r.recording == one_process_recording(duration))
      << "the forged samples changed nothing: this intruder could not show what security prevents";
}

// sign (GMAC) and none (access control only) run too, with the same bits.
TEST(Security, EveryProtectionLevelGivesTheBitsOfOneProcess) {
  const std::string sec = init_into("secure_levels");
  const double duration = 1.0;
  const std::string expected = one_process_recording(duration);
  for (const std::string level : {"sign", "none"}) {
    const std::string out = testing::make_temp_dir("secure_level_" + level);
    std::vector<std::string> argv = launch_argv("paper-secure.yaml", out + "/run", 38, sec, duration);
    argv.insert(argv.end(), {"--set", "dds.security.protection=" + level});
    const Exit e = run(argv, out + "/launch.log", 120);
    ASSERT_EQ(e.code, 0) << level << "\n" << e.log;
    EXPECT_TRUE(testing::read_file(out + "/run/recording.csv") == expected) << level;
  }
}

// Without security, a launch still rejects samples forged from the
// deployment alone (hash and seed): every launch mixes a random nonce into
// its run id. The control: the same launch with the nonce forced to 0 takes
// the forged torque.
TEST(Security, EveryLaunchHasItsOwnRunIdSoSamplesForgedFromTheDeploymentAreRejected) {
  const double duration = 3.0;
  const std::string file = testing::repo_deployment_path("paper-distributed.yaml");
  auto blind_attack = [&](const std::vector<std::string>& extra, const std::string& tag) {
    const std::string out = testing::make_temp_dir("blind_" + tag);
    const pid_t intruder =
        testing::start_process({SBW_INTRUDER_BINARY, file, "--domain", "39", "--seconds", "12", "--duration",
                                std::to_string(duration), "--publish-actuation", "300", "--blind"},
                               out + "/intruder.log");
    std::vector<std::string> argv = launch_argv("paper-distributed.yaml", out + "/run", 39, "", duration);
    argv.insert(argv.end(), extra.begin(), extra.end());
    AttackResult r;
    r.launch = run(argv, out + "/launch.log");
    testing::wait_process(intruder, 60);
    r.intruder.log = testing::read_file(out + "/intruder.log");
    r.counts = intruder_counts(r.intruder.log);
    if (fs::exists(out + "/run/recording.csv")) r.recording = testing::read_file(out + "/run/recording.csv");
    long long discarded = 0;
    if (fs::exists(out + "/run/summary.json"))
      discarded =
          nlohmann::json::parse(testing::read_file(out + "/run/summary.json")).value("foreign_samples_discarded", 0LL);
    return std::make_pair(r, discarded);
  };
  const std::string expected = one_process_recording(duration);
  auto [with_nonce, discarded] = blind_attack({}, "nonce");
  ASSERT_EQ(with_nonce.launch.code, 0) << with_nonce.launch.log;
  EXPECT_GT(with_nonce.counts["matched"], 0) << "the forged writer reached the run\n" << with_nonce.intruder.log;
  EXPECT_GT(discarded, 0) << "the forged samples arrived and were discarded by their run id";
  EXPECT_TRUE(with_nonce.recording == expected);
  auto [without_nonce, ignored] = blind_attack({"--host", "localhost", "--run-nonce", "0"}, "no_nonce");
  EXPECT_FALSE(without_nonce.launch.code == 0 && without_nonce.recording == expected)
      << "with the run id of hash and seed alone, the forged samples should have been taken";
}

// A blind flood - 50 forged samples a millisecond, of another run id -
// against an unsecured lockstep run, Fast DDS and Cyclone DDS: every reader
// discards them where they arrive (dds/middleware.h), so none reaches a
// reader's history or the step loop (no sample is rejected there), the run
// completes with the bits of one process, and the summary counts and shows
// the flood.
TEST(Security, ABlindFloodOfForgedSamplesIsDiscardedOnArrivalAndTheRunCompletes) {
  const double duration = 2.0;
  const std::string file = testing::repo_deployment_path("paper-distributed.yaml");
  const std::string expected = one_process_recording(duration);
  for (const std::string implementation : {"fastdds", "cyclonedds"}) {
    SCOPED_TRACE(implementation);
    const std::string out = testing::make_temp_dir("flood_" + implementation);
    const pid_t intruder =
        testing::start_process({SBW_INTRUDER_BINARY, file, "--domain", "65", "--seconds", "120", "--duration",
                                std::to_string(duration), "--publish-actuation", "300", "--blind", "--per-ms", "50"},
                               out + "/intruder.log");
    // The flood is on before the run starts: it must not hold it at step 0.
    testing::wait_for_file(out + "/intruder.log", 0, 30);
    std::vector<std::string> argv = launch_argv("paper-distributed.yaml", out + "/run", 65, "", duration);
    argv.insert(argv.end(), {"--set", "dds.implementation=" + implementation});
    const Exit e = run(argv, out + "/launch.log", 180);
    kill(intruder, SIGTERM);
    testing::wait_process(intruder, 30);
    ASSERT_EQ(e.code, 0) << e.log;
    EXPECT_TRUE(testing::read_file(out + "/run/recording.csv") == expected) << "the recording differs from one process";
    const nlohmann::json summary = nlohmann::json::parse(testing::read_file(out + "/run/summary.json"));
    const long long discarded = summary.value("foreign_samples_discarded", 0LL);
    EXPECT_GT(discarded, 1000) << "the flood was discarded where it arrived";
    long long rejected = 0;
    for (const auto& p : summary["processes"]) rejected += p.value("rejected_samples", 0LL);
    EXPECT_EQ(rejected, 0) << "no forged sample got as far as the step loop";
    EXPECT_NE(e.log.find("discarded " + std::to_string(discarded) + " samples of another run"), std::string::npos)
        << e.log;
    fs::remove_all(out);
  }
}

TEST(Security, AValidIdentityCannotPublishWhatItsPermissionsDoNotGrant) {
  const std::string sec = init_into("secure_permissions");
  auto try_publish = [&](const std::string& as, const std::string& topic) {
    const std::string log = sec + "/try_" + as + "_" + topic + ".log";
    return run({SBW_INTRUDER_BINARY, testing::repo_deployment_path("paper-secure.yaml"), "--domain", "35", "--seconds",
                "0", "--as", as, "--try-publish", topic, "--security-dir", sec},
               log, 60);
  };
  const Exit sensor = try_publish("sensor", "actuation");
  EXPECT_EQ(sensor.code, 3) << "the sensor's identity may not publish actuation\n" << sensor.log;
  const Exit injector = try_publish("fault_injector", "actuation");
  EXPECT_EQ(injector.code, 0) << "the fault injector's identity may\n" << injector.log;
  const Exit plant = try_publish("plant", "measurement");
  EXPECT_EQ(plant.code, 3) << plant.log;
}

TEST(Security, MissingOrForeignCredentialsAreNamed) {
  const std::string sec = init_into("secure_missing");
  fs::remove(sec + "/plant.cert.pem");
  const std::string out = testing::make_temp_dir("secure_missing_run");
  std::vector<std::string> argv = launch_argv("paper-secure.yaml", out + "/run", 36, sec, 1.0);
  argv.insert(argv.end(), {"--set", "dds.match_timeout=3"});  // the others stop waiting for the refused one sooner
  Exit e = run(argv, out + "/launch.log", 120);
  EXPECT_NE(e.code, 0);
  EXPECT_NE(e.log.find("process 'plant': the identity certificate " + sec + "/plant.cert.pem is missing"),
            std::string::npos)
      << e.log;

  // A certificate of another CA in its place.
  const std::string other = init_into("secure_other_ca");
  fs::copy_file(other + "/plant.cert.pem", sec + "/plant.cert.pem");
  fs::copy_file(other + "/plant.key.pem", sec + "/plant.key.pem", fs::copy_options::overwrite_existing);
  argv = launch_argv("paper-secure.yaml", out + "/run2", 36, sec, 1.0);
  argv.insert(argv.end(), {"--set", "dds.match_timeout=3"});
  e = run(argv, out + "/launch2.log", 120);
  EXPECT_NE(e.code, 0);
  EXPECT_NE(e.log.find("DDS security refused the participant of 'plant': the identity certificate " + sec +
                       "/plant.cert.pem does not verify against the CA"),
            std::string::npos)
      << e.log;
}

// The same secured deployment checked out at two paths (two hosts of one
// run) has one deployment hash, although its security directory is made
// absolute; each host would otherwise reject the other's samples. What the
// security settings say still counts.
TEST(Security, TheDeploymentHashDoesNotDependOnWhereTheSecurityFilesAre) {
  const std::string dir = testing::make_temp_dir("secure_elsewhere");
  fs::create_directories(dir + "/deployment");
  fs::copy_file(testing::repo_deployment_path("paper-secure.yaml"), dir + "/deployment/paper-secure.yaml");
  const Deployment here = load_deployment(testing::repo_deployment_path("paper-secure.yaml"), builtin_components());
  const Deployment there = load_deployment(dir + "/deployment/paper-secure.yaml", builtin_components());
  EXPECT_NE(here.dds.security.resolved_directory, there.dds.security.resolved_directory);
  EXPECT_EQ(here.hash, there.hash);
  EXPECT_EQ(here.run_id, there.run_id);
  const Deployment signed_only = load_deployment(testing::repo_deployment_path("paper-secure.yaml"),
                                                 builtin_components(), {Override("dds.security.protection", "sign")});
  EXPECT_NE(signed_only.hash, here.hash);
  fs::remove_all(dir);
}

TEST(SecurityInit, PermissionsFollowTheWiringAndAnExistingCaIsKept) {
  const std::string sec = init_into("secure_wiring");
  const std::string plant = testing::read_file(sec + "/plant.permissions.xml");
  const std::string publish = plant.substr(plant.find("<publish>"), plant.find("</publish>") - plant.find("<publish>"));
  const std::string subscribe =
      plant.substr(plant.find("<subscribe>"), plant.find("</subscribe>") - plant.find("<subscribe>"));
  // Its own step reports (runtime/process_plan.h steps_topic) to publish; any peer's to read.
  EXPECT_EQ(publish,
            "<publish><topics><topic>sbw_plant_state</topic><topic>sbw_progress</topic>"
            "<topic>sbw_steps_plant</topic></topics>");
  EXPECT_EQ(subscribe,
            "<subscribe><topics><topic>sbw_actuation</topic><topic>sbw_progress</topic>"
            "<topic>sbw_steps_*</topic></topics>");
  EXPECT_NE(plant.find("<subject_name>CN=plant,O=sbw</subject_name>"), std::string::npos);
  // Security is transport, not scenario: the identity of what is simulated is paper-distributed.yaml's.
  EXPECT_EQ(
      load_deployment(testing::repo_deployment_path("paper-secure.yaml"), builtin_components()).scenario_hash,
      load_deployment(testing::repo_deployment_path("paper-distributed.yaml"), builtin_components()).scenario_hash);
  // A second init does not replace the CA silently.
  const Exit again = run({SBW_BINARY, "security", "init", testing::repo_deployment_path("paper-secure.yaml"), "--set",
                          "dds.security.directory=" + sec},
                         sec + "/../init2.log", 60);
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.log.find("already holds a CA"), std::string::npos) << again.log;
}

// Private keys one `git add .` from a commit: init refuses a directory in a
// git work tree that git does not ignore, writes nothing there, and says
// why; an ignored directory, or --force, is accepted.
TEST(SecurityInit, RefusesToWriteKeysIntoAGitWorkTreeThatDoesNotIgnoreThem) {
  if (std::system("git --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "git is not installed";
  const std::string tree = testing::make_temp_dir("secure_git_tree");
  ASSERT_EQ(std::system(("git init -q " + tree).c_str()), 0);
  auto init = [&](const std::string& dir, bool force) {
    std::vector<std::string> argv = {SBW_BINARY, "security",
                                     "init",     testing::repo_deployment_path("paper-secure.yaml"),
                                     "--set",    "dds.security.directory=" + dir};
    if (force) argv.push_back("--force");
    return run(argv, tree + ".log", 60);
  };
  const Exit refused = init(tree + "/keys", false);
  EXPECT_EQ(refused.code, 2) << refused.log;
  EXPECT_NE(refused.log.find("is inside the git work tree " + tree + " and not ignored by it"), std::string::npos)
      << refused.log;
  EXPECT_FALSE(fs::exists(tree + "/keys")) << "nothing may be written where it was refused";

  std::ofstream(tree + "/.gitignore") << "/ignored/\n";
  EXPECT_EQ(init(tree + "/ignored/keys", false).code, 0);
  EXPECT_TRUE(fs::exists(tree + "/ignored/keys/ca.key.pem"));
  EXPECT_EQ(init(tree + "/keys", true).code, 0) << "--force writes there anyway";
  EXPECT_TRUE(fs::exists(tree + "/keys/plant.key.pem"));
  fs::remove_all(tree);
}

}  // namespace
}  // namespace sbw
